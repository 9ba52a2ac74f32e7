"""ROS 2 for the graph: rosbag2/MCAP recordings (`bag`), the messages (`messages`), topics over Zenoh."""
