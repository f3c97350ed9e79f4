# (owned by the DDS work: participant/QoS set-up, lock-step endpoints, nodes, launcher)
