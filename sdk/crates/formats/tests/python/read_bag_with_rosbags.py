"""Reads a bag written by eventlab-formats with the independent `rosbags` library.

Prints one JSON object: per connection (topic, msgtype, stored md5, md5 rosbags computes
from the stored definition), message counts, and a summary of every dvs_msgs/EventArray
event (count, ON count, first/last ns, sums of x and y), so the Rust test can compare.
Usage: python3 read_bag_with_rosbags.py BAG
"""
import json
import sys

from rosbags.rosbag1 import Reader
from rosbags.typesys import Stores, get_typestore, get_types_from_msg


def main(path):
    store = get_typestore(Stores.ROS1_NOETIC)
    out = {"connections": [], "events": 0, "on": 0, "first": None, "last": None,
           "sum_x": 0, "sum_y": 0, "imu": 0, "images": 0, "image_bytes": 0}
    with Reader(path) as reader:
        for c in reader.connections:
            store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c in reader.connections:
            _, md5 = store.generate_msgdef(c.msgtype)
            out["connections"].append({"topic": c.topic, "msgtype": c.msgtype,
                                       "md5": c.digest, "md5_computed": md5,
                                       "count": c.msgcount})
        for conn, _, raw in reader.messages():
            msg = store.deserialize_ros1(raw, conn.msgtype)
            if conn.msgtype.endswith("EventArray"):
                for e in msg.events:
                    t = e.ts.sec * 1_000_000_000 + e.ts.nanosec
                    if out["first"] is None:
                        out["first"] = t
                    out["last"] = t
                    out["events"] += 1
                    out["on"] += int(bool(e.polarity))
                    out["sum_x"] += e.x
                    out["sum_y"] += e.y
            elif conn.msgtype.endswith("Imu"):
                out["imu"] += 1
            elif conn.msgtype.endswith("Image"):
                out["images"] += 1
                out["image_bytes"] += len(msg.data)
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
