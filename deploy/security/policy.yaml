# Who may publish and subscribe what on a secure amsys domain. amsys-security makes a keystore
# from this file (docs/security.md): a certificate and key per identity and DDS vendor, signed
# permissions per identity, and the domain's signed governance.
# Topics are the short names of `amsys-topic list` (amsys/NAME on DDS); "*" is every topic.
# An executable uses the identity named for it below unless --security-identity says otherwise.

# The domain ids the governance covers and the permissions grant (amsys-security --domains).
# At most 0-230: Cyclone DDS 0.10 refuses a governance or permissions file naming a higher id.
domains: {min: 0, max: 230}

# Encrypted and authenticated (AES-GCM): the loop itself and every command that moves the vehicle.
# The other topics are signed by discovery only, readable and writable only as granted below.
encrypted_topics: [measurement, state_estimate, actuator_command, trajectory, task_goal,
                   fault_command, payload_event]

identities:
  plant:
    used_by: amsys-plant
    publish: [measurement, truth, plant_fault_state]
    subscribe: [actuator_command, fault_command, payload_event]
  estimator:
    used_by: amsys-estimator
    publish: [state_estimate]
    subscribe: [measurement, actuator_command]
  planner:
    used_by: amsys-planner
    publish: [trajectory]
    subscribe: [task_goal, plant_fault_state]
  controller:
    used_by: amsys-controller
    # The one identity that may command the actuators.
    publish: [actuator_command, controller_status]
    subscribe: [state_estimate, trajectory]
  supervisor:
    used_by: amsys-supervisor
    # Plays the scenario: its goals, fault and payload events.
    publish: [task_goal, fault_command, payload_event, health, fault_diagnosis]
    subscribe: [measurement, state_estimate, actuator_command, controller_status, trajectory,
                plant_fault_state]
  operator:
    used_by: amsys-fault, amsys-topic pub, amsys-latency
    publish: [fault_command, payload_event, task_goal, latency_ping, latency_pong]
    subscribe: [plant_fault_state, health, fault_diagnosis, latency_ping, latency_pong]
  observer:
    used_by: amsys-record, amsys-topic echo/hz/list
    # Read-only: may read everything, write nothing.
    publish: []
    subscribe: ["*"]
