# The default deployment: all five services on this host over Fast DDS; the loop (plant,
# estimator, controller) on core 1, the planner, the supervisor and the recorder on core 0,
# which on this kind of VM wakes threads late more often (docs/benchmarks.md, "Wake-up floor
# per core"). The same as all-fastdds.yaml.
# Format: deploy/deployments/README.md. Started by deploy/launch.sh --deployment single-host.yaml.
name: single-host
domain: 0
# The run ends when this service exits: the supervisor stops at the scenario's duration.
ends_with: supervisor
recorder:
  dds: fastdds
  core: 0
services:
  - name: plant
    executable: amsys-plant
    host: local
    dds: fastdds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: estimator
    executable: amsys-estimator
    host: local
    dds: fastdds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: planner
    executable: amsys-planner
    host: local
    dds: fastdds
    core: 0
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: controller
    executable: amsys-controller
    host: local
    dds: fastdds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: supervisor
    executable: amsys-supervisor
    host: local
    dds: fastdds
    core: 0
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
