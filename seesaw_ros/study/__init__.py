"""Parameter studies: a base experiment run over a grid of overrides on a pool of rigs.

- :mod:`~seesaw_ros.study.spec`: the study file, validated (no ROS);
- :mod:`~seesaw_ros.study.table`: a run's bag compared with theory, the result table (no ROS);
- :mod:`~seesaw_ros.study.plot`: the stability map of the first two axes (no ROS);
- :mod:`~seesaw_ros.study.coordinator`: the runs fanned out over local and discovered rigs
  (rclpy imported in its threads only).
"""
