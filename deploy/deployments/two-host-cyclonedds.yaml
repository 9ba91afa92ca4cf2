# Two hosts, one vendor: two-host.yaml on Cyclone DDS. The plant and the estimator on the
# vehicle host, the planner, the controller and the supervisor on the ground host, all on Cyclone
# DDS; every control period the state estimate goes up the link and the actuator command comes
# back down. The recorder on the vehicle host, beside the plant: during a link cut it keeps
# recording the vehicle's truth and failsafe. The hosts are the namespaces of deploy/bench.sh
# (deploy/bench.sh up first); each service's DDS interface is its namespace's veth.
# Format: deploy/deployments/README.md. Started by deploy/launch.sh --deployment
# two-host-cyclonedds.yaml.
name: two-host-cyclonedds
domain: 0
dds: cyclonedds
ends_with: supervisor
recorder:
  host: netns:amsys-vehicle
  core: 0
services:
  - name: plant
    host: netns:amsys-vehicle
    core: 1
    args: [--rt-priority, "50"]  # SCHED_FIFO when permitted, else a warning
  - name: estimator
    host: netns:amsys-vehicle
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
