"""Writes ECD text events into a ROS1 bag with the independent `rosbags` writer.

Usage: python3 write_bag_with_rosbags.py EVENTS_TXT OUT_BAG {none,bz2,lz4} EVENTS_PER_MSG MAX_EVENTS
Times are parsed from the decimal text exactly (integer nanoseconds), like the Rust reader.
"""
import sys

from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

EVENT = "uint16 x\nuint16 y\ntime ts\nbool polarity\n"
ARRAY = "std_msgs/Header header\nuint32 height\nuint32 width\ndvs_msgs/Event[] events\n"


def ns(text):
    whole, _, frac = text.partition(".")
    return int(whole) * 1_000_000_000 + int((frac + "000000000")[:9])


def main(txt, out, compression, per_msg, max_events):
    store = get_typestore(Stores.ROS1_NOETIC)
    store.register(get_types_from_msg(EVENT, "dvs_msgs/msg/Event"))
    store.register(get_types_from_msg(ARRAY, "dvs_msgs/msg/EventArray"))
    Event = store.types["dvs_msgs/msg/Event"]
    Array = store.types["dvs_msgs/msg/EventArray"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    events = []
    with open(txt) as f:
        for line in f:
            if len(events) >= max_events:
                break
            t, x, y, p = line.split()
            t = ns(t)
            events.append(Event(x=int(x), y=int(y), ts=Time(sec=t // 10**9, nanosec=t % 10**9), polarity=p == "1"))
    writer = Writer(out)
    if compression != "none":
        writer.set_compression(getattr(Writer.CompressionFormat, compression.upper()))
    with writer:
        conn = writer.add_connection("/dvs/events", "dvs_msgs/msg/EventArray", typestore=store)
        for seq, start in enumerate(range(0, len(events), per_msg)):
            batch = events[start:start + per_msg]
            last = batch[-1].ts
            msg = Array(header=Header(seq=seq, stamp=last, frame_id="cam"), height=180, width=240, events=batch)
            stamp = last.sec * 10**9 + last.nanosec
            writer.write(conn, stamp, store.serialize_ros1(msg, "dvs_msgs/msg/EventArray"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]))
