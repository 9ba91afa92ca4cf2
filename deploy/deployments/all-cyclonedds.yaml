# Every service and the recorder on Cyclone DDS; the loop (plant, estimator, controller) on
# core 1, the planner, the supervisor and the recorder on core 0.
# Format: deploy/deployments/README.md. Started by deploy/launch.sh --deployment all-cyclonedds.yaml.
name: all-cyclonedds
domain: 0
# The run ends when this service exits: the supervisor stops at the scenario's duration.
ends_with: supervisor
recorder:
  dds: cyclonedds
  core: 0
services:
  - name: plant
    executable: amsys-plant
    host: local
    dds: cyclonedds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: estimator
    executable: amsys-estimator
    host: local
    dds: cyclonedds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: planner
    executable: amsys-planner
    host: local
    dds: cyclonedds
    core: 0
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: controller
    executable: amsys-controller
    host: local
    dds: cyclonedds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: supervisor
    executable: amsys-supervisor
    host: local
    dds: cyclonedds
    core: 0
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
