"""ROS 2 for the graph, without a ROS installation (docs/ros.md).

Modules, one purpose each: `messages` (the ROS 2 message of each signal kind, rosbags' typestore and CDR, the
per-topic encoder), `bag` (rosbag2 recordings with MCAP storage, for the Tracers, and reading them back),
`wire` (rmw_zenoh's key expressions, attachment and liveliness tokens), `node` (the session's ROS 2 node on
an eclipse-zenoh session), `publish` (RosPublish, RosJointState), `subscribe` (RosSubscribe). The remote
prompt as the `run_command` service lives with the other servers, in `sotshell/remote/ros_command.py`.
eclipse-zenoh and rosbags are imported only when a node or a recording is made (`pip install -e '.[ros]'`).
"""
