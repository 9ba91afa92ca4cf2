# Two hosts and two vendors: the plant and the estimator on Cyclone DDS on the vehicle host, the
# planner, the controller and the supervisor on Fast DDS on the ground host. The state estimate
# (Cyclone to Fast DDS) and the actuator command (Fast DDS to Cyclone) cross both the link and a
# vendor boundary every control period. The recorder on the vehicle host, on Cyclone DDS. The
# hosts are the namespaces of deploy/bench.sh (deploy/bench.sh up first).
# Format: deploy/deployments/README.md.
name: two-host-mixed-vendor
domain: 0
dds: fastdds
ends_with: supervisor
recorder:
  host: netns:amsys-vehicle
  dds: cyclonedds
  core: 0
services:
  - name: plant
    host: netns:amsys-vehicle
    dds: cyclonedds
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: estimator
    host: netns:amsys-vehicle
    dds: cyclonedds
    core: 1
    args: [--rt-priority, "50"]
  - name: planner
    host: netns:amsys-ground
    core: 0
    args: [--rt-priority, "50"]
  - name: controller
    host: netns:amsys-ground
    core: 1
    args: [--rt-priority, "50"]
  - name: supervisor
    host: netns:amsys-ground
    core: 0
    args: [--rt-priority, "50"]
