"""
Graphs for tests, benchmarks and studies: nodes in one process or as OS processes, no launch.

``graph`` builds a launch-free graph on a reserved ROS domain with loopback discovery (in
process, an executor thread per node; or the installed executables as processes) and the
helpers to wait on it; ``faults`` is the fault-injection campaign run on such a graph.
"""
