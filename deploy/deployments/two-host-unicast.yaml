# Two hosts as in two-host.yaml (Fast DDS), with unicast discovery: every participant is given
# the addresses of the deployment's hosts as static peers and sends no multicast at all, for
# networks that drop multicast (Wi-Fi, cloud VPCs, some switches). The hosts are the namespaces
# of deploy/bench.sh (deploy/bench.sh up first).
# Format: deploy/deployments/README.md.
name: two-host-unicast
domain: 0
dds: fastdds
ends_with: supervisor
# Each participant is given every host's address (Cyclone Peers, Fast DDS initial peers) and
# multicast is off: discovery works on links that drop multicast.
discovery: unicast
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
