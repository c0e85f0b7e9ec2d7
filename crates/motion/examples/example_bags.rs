//! Writes three example ROS 2 bags of a plunge-and-stroke demonstration into a folder:
//! `demo1.mcap` … `demo3.mcap` (depth and speed scaled by 0.9, 1.0 and 1.15), each with a
//! `geometry_msgs/msg/WrenchStamped` topic at 1 kHz, `PoseStamped` and `TwistStamped`
//! topics at 250 Hz, header stamps jittered by up to 0.2 ms, 6 s, zstd chunks. The bytes
//! are the same on every run.
//!
//! ```sh
//! cargo run -p forcegen-motion --example example_bags -- /tmp/bags
//! ```

#[path = "support/ros2_bag.rs"]
mod ros2_bag;

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "bags".into());
    let dir = std::path::Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    for (k, s) in [0.9, 1.0, 1.15].into_iter().enumerate() {
        let topics = ros2_bag::demo_topics(s, 6.0, 1000.0, 250.0, 200_000, true);
        let path = dir.join(format!("demo{}.mcap", k + 1));
        ros2_bag::write_file(&path, &ros2_bag::mcap_bytes(&topics, ros2_bag::Compress::Zstd));
        println!("{}", path.display());
    }
}
