//! Message definitions and MD5 sums written into connection records.
//!
//! ROS tools check a connection's `md5sum` against their compiled message types, so the
//! sums must be the canonical ones. They were computed from these exact definitions with
//! rosbags' type system (`generate_msgdef`), and a test re-checks them when rosbags is
//! installed.

/// `dvs_msgs/EventArray`.
pub const EVENT_ARRAY_TYPE: &str = "dvs_msgs/EventArray";
/// MD5 of `dvs_msgs/EventArray`.
pub const EVENT_ARRAY_MD5: &str = "5e8beee5a6c107e504c2e78903c224b8";
/// Full definition (with dependencies) of `dvs_msgs/EventArray`.
pub const EVENT_ARRAY_DEF: &str = "std_msgs/Header header
uint32 height
uint32 width
dvs_msgs/Event[] events
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: dvs_msgs/Event
uint16 x
uint16 y
time ts
bool polarity
";

/// `sensor_msgs/Imu`.
pub const IMU_TYPE: &str = "sensor_msgs/Imu";
/// MD5 of `sensor_msgs/Imu`.
pub const IMU_MD5: &str = "6a62c6daae103f4ff57a132d6f95cec2";
/// Full definition of `sensor_msgs/Imu`.
pub const IMU_DEF: &str = "std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

/// `sensor_msgs/Image`.
pub const IMAGE_TYPE: &str = "sensor_msgs/Image";
/// MD5 of `sensor_msgs/Image`.
pub const IMAGE_MD5: &str = "060021388200f6f0f447d0fcd9c64743";
/// Full definition of `sensor_msgs/Image`.
pub const IMAGE_DEF: &str = "std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
";
