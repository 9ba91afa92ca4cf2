# The low-latency variant of single-host.yaml (docs/benchmarks.md, "Loop latency"): the same
# services, vendors and cores; the loop (plant, estimator, controller) at SCHED_FIFO 80, above
# the planner and the supervisor (50), and each of the three holds /dev/cpu_dma_latency at 0
# (--no-idle) while it runs. Both need root; refused, each is a warning and the run goes on.
# Format: deploy/deployments/README.md. Started by deploy/launch.sh --deployment single-host-lowlat.yaml.
name: single-host-lowlat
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
    args: [--rt-priority, "80", --no-idle]  # SCHED_FIFO 80, /dev/cpu_dma_latency held at 0
  - name: estimator
    executable: amsys-estimator
    host: local
    dds: fastdds
    core: 1
    args: [--rt-priority, "80", --no-idle]  # SCHED_FIFO 80, /dev/cpu_dma_latency held at 0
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
    args: [--rt-priority, "80", --no-idle]  # SCHED_FIFO 80, /dev/cpu_dma_latency held at 0
  - name: supervisor
    executable: amsys-supervisor
    host: local
    dds: fastdds
    core: 0
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
