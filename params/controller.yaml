# One simulated cell (robot side). Run one per namespace, e.g.
#   ros2 run masl_ros controller --ros-args -r __ns:=/cell_1 --params-file <share>/params/controller.yaml
/**:
  ros__parameters:
    cell_id: ''
    task: valve_body
    # valve body: lateral start offsets uniform in +-3 mm on x and y, 1 mm diametral clearance
    task_options: '{offset_range_m: 0.003, clearance_m: 0.001}'
    wrench_rate_hz: 0.0
    max_queued_attempts: 1000
