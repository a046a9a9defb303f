# The advcomm pipeline. Paths reach stages only through their cmd; params.yaml holds
# every value. Stages loop over params.yaml: `foreach: ${scenarios}` gives one stage per
# scenario section (`${key}`), the matrices cross them with `agents.types`, so a scenario
# section or an agent type added there adds its stages here unedited. A stage that reads
# a whole family depends on its folder (data/<s>/messages, .../rollouts, reports/scenarios).
# Every stage covers all of `seeds`: a path with {seed} (left alone by DVC and the shell)
# is filled in per seed by the stage, which runs the seeds side by side (parallel.workers)
# and keeps finished ones (persist: true, with a stamp per seed), so adding a seed runs
# only its work. See README, docs/architecture.md and docs/decisions.md ("Seeds").
stages:
  random_baseline:
    foreach: ${scenarios}
    do:
      cmd: python stages/random_baseline.py --scenario ${key} --out data/${key}/random_baseline.json
      deps:
        - stages/random_baseline.py
        - src/advcomm/__init__.py
        - src/advcomm/baselines.py
        - src/advcomm/cli.py
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
      params:
        - seeds
        - check
        - scenarios.${key}
      outs:   # a check of the scenario, not a result: not among the headline metrics
        - data/${key}/random_baseline.json:
            cache: false

  train_coop:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_coop.py --scenario ${key} --out data/${key}/coop/seed_{seed}
        --checkpoints data/${key}/checkpoints/coop/seed_{seed}
      deps:
        - stages/train_coop.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
      params:
        - seeds
        - device
        - model
        - training
        - schedule.cooperative_iterations
        - scenarios.${key}
      outs:
        - data/${key}/coop:                    # seed_<k>/: policy.pt, curve.csv
            persist: true                      # finished seeds are kept (stamps)
        - data/${key}/checkpoints/coop:        # resume after a kill: kept between runs
            persist: true
            cache: false

  train_adversary:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/train_adversary.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --coop-policy data/${item.scenario}/coop/seed_{seed}/policy.pt
      --out data/${item.scenario}/adv/${item.agent_type}/seed_{seed}
      --checkpoints data/${item.scenario}/checkpoints/adv/${item.agent_type}/seed_{seed}
    deps:
      - stages/train_adversary.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/coop
    params:
      - seeds
      - device
      - model
      - training
      - agents
      - schedule.adversary_iterations
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/adv/${item.agent_type}:
          persist: true
      - data/${item.scenario}/checkpoints/adv/${item.agent_type}:
          persist: true
          cache: false

  train_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_omniscient.py --scenario ${key}
        --malicious-policy data/${key}/adv/malicious/seed_{seed}/policy.pt
        --detector data/${key}/detector/seed_{seed}/detector.pt
        --out data/${key}/adv/omniscient/seed_{seed}
        --checkpoints data/${key}/checkpoints/adv/omniscient/seed_{seed}
      deps:
        - stages/train_omniscient.py
        - src/advcomm/__init__.py
        - src/advcomm/adaptive.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/defences
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/malicious
        - data/${key}/detector
      params:
        - seeds
        - device
        - model
        - training
        - detection.filter
        - schedule.omniscient_iterations
        - scenarios.${key}
      outs:
        - data/${key}/adv/omniscient:
            persist: true
        - data/${key}/checkpoints/adv/omniscient:
            persist: true
            cache: false

  train_adaptive:   # an attacker against each defence of defences.adaptive (the filter's: train_omniscient)
    matrix:
      scenario: ${scenarios}
      defence: ${defences.adaptive}
    cmd: >-
      python stages/train_adaptive.py --scenario ${item.scenario} --defence ${item.defence}
      --malicious-policy data/${item.scenario}/adv/malicious/seed_{seed}/policy.pt
      --detector data/${item.scenario}/detector/seed_{seed}/detector.pt
      --ensemble data/${item.scenario}/ensemble/seed_{seed}/policy.pt
      --out data/${item.scenario}/adv/adaptive_${item.defence}/seed_{seed}
      --checkpoints data/${item.scenario}/checkpoints/adv/adaptive_${item.defence}/seed_{seed}
    deps:
      - stages/train_adaptive.py
      - src/advcomm/__init__.py
      - src/advcomm/adaptive.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/defences
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/rollouts
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/adv/malicious
      - data/${item.scenario}/detector   # each seed reads only the files its defence does
      - data/${item.scenario}/ensemble
    params:
      - seeds
      - device
      - model
      - training
      - agents
      - detection.filter
      - defences.ablation_ensemble   # the ensemble's k and samples; the filters' are detection.filter
      - schedule.adaptive_iterations
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/adv/adaptive_${item.defence}:
          persist: true
      - data/${item.scenario}/checkpoints/adv/adaptive_${item.defence}:
          persist: true
          cache: false

  train_ensemble:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_ensemble.py --scenario ${key}
        --cooperative-policy data/${key}/coop/seed_{seed}/policy.pt
        --out data/${key}/ensemble/seed_{seed}
        --checkpoints data/${key}/checkpoints/ensemble/seed_{seed}
      deps:
        - stages/train_ensemble.py
        - src/advcomm/__init__.py
        - src/advcomm/adaptive.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/defences
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/coop
      params:
        - seeds
        - device
        - model
        - training
        - schedule.ensemble_iterations
        - defences.ablation_ensemble.k
        - scenarios.${key}
      outs:
        - data/${key}/ensemble:
            persist: true
        - data/${key}/checkpoints/ensemble:
            persist: true
            cache: false

  collect_cooperative:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/collect_messages.py --scenario ${key} --agent-type cooperative
        --policy data/${key}/coop/seed_{seed}/policy.pt
        --out data/${key}/messages/cooperative/seed_{seed}.npz
      deps:
        - stages/collect_messages.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/coop
      params:
        - seeds
        - collect
        - agents
        - scenarios.${key}
      outs:
        - data/${key}/messages/cooperative:
            persist: true

  message_worth:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/message_worth.py --scenario ${key}
        --policy data/${key}/coop/seed_{seed}/policy.pt
        --intact data/${key}/messages/cooperative/seed_{seed}.npz
        --out reports/scenarios/${key}/messages/seed_{seed}/message_worth.csv
      deps:
        - stages/message_worth.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/events.py
        - src/advcomm/evaluation/returns.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/scripted
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/coop
        - data/${key}/messages/cooperative
      params:
        - seeds
        - collect
        - scenarios.${key}
      outs:
        - reports/scenarios/${key}/messages:   # seed_<k>/message_worth.csv: paired replays; events.csv: their counters and the scripted teams
            persist: true
            cache: false

  collect_messages:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/collect_messages.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --policy data/${item.scenario}/adv/${item.agent_type}/seed_{seed}/policy.pt
      --out data/${item.scenario}/messages/${item.agent_type}/seed_{seed}.npz
    deps:
      - stages/collect_messages.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/rollouts
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/adv/${item.agent_type}
    params:
      - seeds
      - collect
      - agents
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/messages/${item.agent_type}:
          persist: true

  collect_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/collect_messages.py --scenario ${key} --agent-type omniscient
        --policy data/${key}/adv/omniscient/seed_{seed}/policy.pt
        --out data/${key}/messages/omniscient/seed_{seed}.npz
      deps:
        - stages/collect_messages.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/omniscient
      params:
        - seeds
        - collect
        - agents
        - scenarios.${key}
      outs:
        - data/${key}/messages/omniscient:
            persist: true

  stats:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/stats.py --scenario ${key} --logs data/${key}/messages
        --tables reports/scenarios/${key}/stats --metrics reports/metrics/stats_${key}.json
        --figure reports/scenarios/${key}/coherence_decay.png
      deps:
        - stages/stats.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/events.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/messages
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/report/__init__.py
        - src/advcomm/report/plots.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_layout.py
        - src/advcomm/stats
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/messages
      params:
        - seeds
        - stats
        - agents.types
      outs:
        - reports/scenarios/${key}/stats:
            cache: false
        - reports/scenarios/${key}/coherence_decay.png:
            cache: false
        - reports/metrics/stats_${key}.json:   # per-seed statistics: a file, not a headline
            cache: false
      plots:
        - reports/scenarios/${key}/coherence_decay.csv:
            cache: false
            x: lag
            y: autocorrelation_mean

  train_detector:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_detector.py --scenario ${key}
        --log data/${key}/messages/cooperative/seed_{seed}.npz
        --out data/${key}/detector/seed_{seed}
      deps:
        - stages/train_detector.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/messages
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/messages/cooperative
      params:
        - seeds
        - detection
      outs:
        - data/${key}/detector:
            persist: true

  score:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/score.py --agent-type ${item.agent_type}
      --log data/${item.scenario}/messages/${item.agent_type}/seed_{seed}.npz
      --detectors data/${item.scenario}/detector/seed_{seed}
      --out data/${item.scenario}/scores/${item.agent_type}/seed_{seed}.json
    deps:
      - stages/score.py
      - src/advcomm/__init__.py
      - src/advcomm/cli.py
      - src/advcomm/comms/__init__.py
      - src/advcomm/comms/filter.py
      - src/advcomm/comms/graph.py
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/detection.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/validation.py
      - data/${item.scenario}/detector
      - data/${item.scenario}/messages/${item.agent_type}
    params:
      - seeds
      - detection.filter
    outs:
      - data/${item.scenario}/scores/${item.agent_type}:
          persist: true

  filtered_rollouts:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/filtered_rollouts.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --policy data/${item.scenario}/adv/${item.agent_type}/seed_{seed}/policy.pt
      --detector data/${item.scenario}/detector/seed_{seed}/detector.pt
      --unfiltered data/${item.scenario}/messages/${item.agent_type}/seed_{seed}.npz
      --out-log data/${item.scenario}/rollouts/${item.agent_type}/seed_{seed}_filtered.npz
      --out data/${item.scenario}/rollouts/${item.agent_type}/seed_{seed}.json
    deps:
      - stages/filtered_rollouts.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/returns.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/rollouts
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/adv/${item.agent_type}
      - data/${item.scenario}/detector
      - data/${item.scenario}/messages/${item.agent_type}
    params:
      - seeds
      - collect
      - agents
      - detection.filter
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/rollouts/${item.agent_type}:
          persist: true

  filtered_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/filtered_rollouts.py --scenario ${key} --agent-type omniscient
        --policy data/${key}/adv/omniscient/seed_{seed}/policy.pt
        --detector data/${key}/detector/seed_{seed}/detector.pt
        --unfiltered data/${key}/messages/omniscient/seed_{seed}.npz
        --out-log data/${key}/rollouts/omniscient/seed_{seed}_filtered.npz
        --out data/${key}/rollouts/omniscient/seed_{seed}.json
      deps:
        - stages/filtered_rollouts.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/returns.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/omniscient
        - data/${key}/detector
        - data/${key}/messages/omniscient
      params:
        - seeds
        - collect
        - agents
        - detection.filter
        - scenarios.${key}
      outs:
        - data/${key}/rollouts/omniscient:
            persist: true

  defences:
    matrix:
      scenario: ${scenarios}
      defence: ${defences.run}
    cmd: >-
      python stages/defences.py --scenario ${item.scenario} --defence ${item.defence}
      --team-policy data/${item.scenario}/coop/seed_{seed}/policy.pt
      --adversaries data/${item.scenario}/adv
      --detector data/${item.scenario}/detector/seed_{seed}/detector.pt
      --ensemble data/${item.scenario}/ensemble/seed_{seed}/policy.pt
      --messages data/${item.scenario}/messages --rollouts data/${item.scenario}/rollouts
      --multi data/${item.scenario}/multi
      --out reports/scenarios/${item.scenario}/defences/${item.defence}/seed_{seed}.csv
    deps:
      - stages/defences.py
      - src/advcomm/__init__.py
      - src/advcomm/adaptive.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/defences
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/engine.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/defence_rows.py
      - src/advcomm/evaluation/returns.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/rollouts
      - src/advcomm/scenarios
      - src/advcomm/seed_jobs.py
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/coop
      - data/${item.scenario}/adv
      - data/${item.scenario}/detector
      - data/${item.scenario}/ensemble
      - data/${item.scenario}/messages
      - data/${item.scenario}/rollouts
      - data/${item.scenario}/multi
    params:
      - seeds
      - collect
      - agents
      - detection.filter
      - defences.run        # which adaptive attackers every defence meets
      - defences.ablation_ensemble
      - defences.adaptive
      - scenarios.${item.scenario}
    outs:
      - reports/scenarios/${item.scenario}/defences/${item.defence}:   # seed_<k>.csv
          persist: true
          cache: false

  detection_tables:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/detection_tables.py --scenario ${key} --scores data/${key}/scores
        --rollouts data/${key}/rollouts --tables reports/scenarios/${key}/detection
      deps:
        - stages/detection_tables.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/evaluation/tables.py
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/scores
        - data/${key}/rollouts
      params:
        - seeds
        - agents.types
      outs:
        - reports/scenarios/${key}/detection:
            cache: false

  multi_adversary:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/multi_adversary.py --scenario ${key}
        --malicious-policy data/${key}/adv/malicious/seed_{seed}/policy.pt
        --detector data/${key}/detector/seed_{seed}/detector.pt --out data/${key}/multi/seed_{seed}
      deps:
        - stages/multi_adversary.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/engine.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/detection.py
        - src/advcomm/evaluation/returns.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/seed_jobs.py
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/malicious
        - data/${key}/detector
      params:
        - seeds
        - collect
        - detection.filter
        - scenarios.${key}
      outs:
        - data/${key}/multi:
            persist: true

  adversary_tables:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/adversary_tables.py --rollouts data/${key}/rollouts
        --multi data/${key}/multi --tables reports/scenarios/${key}/adversaries
      deps:
        - stages/adversary_tables.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/evaluation/tables.py
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/rollouts
        - data/${key}/multi
      params:
        - seeds
      outs:
        - reports/scenarios/${key}/adversaries:
            cache: false

  learning:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/learning.py --scenario ${key} --data data
        --out reports/scenarios/${key}/learning --plots reports/scenarios/${key}/curves
      deps:
        - stages/learning.py
        - src/advcomm/__init__.py
        - src/advcomm/adaptive.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/evaluation/tables.py
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/report/__init__.py
        - src/advcomm/report/over_seeds.py
        - src/advcomm/report/verdicts
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/coop
        - data/${key}/adv
        - data/${key}/ensemble
      params:
        - seeds
        - agents.types
        - defences.run
        - defences.adaptive
      outs:
        - reports/scenarios/${key}/learning:
            cache: false
      plots:   # every training curve, one file a curve and seed: dvc plots show / diff
        - reports/scenarios/${key}/curves:   # cached, so dvc plots diff reads other revisions
            x: iteration
            y: return

  report:
    cmd: >-
      python stages/report.py --scenarios reports/scenarios
      --reference reference/thesis_tables.csv --thesis-verdicts reference/thesis_verdicts.csv
      --out reports
    deps:
      - stages/report.py
      - src/advcomm/__init__.py
      - src/advcomm/adaptive.py
      - src/advcomm/cli.py
      - src/advcomm/devices.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/defence_rows.py
      - src/advcomm/evaluation/events.py
      - src/advcomm/evaluation/returns.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/evaluation/tables.py
      - src/advcomm/messages
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/report/__init__.py
      - src/advcomm/report/adaptive.py
      - src/advcomm/report/document.py
      - src/advcomm/report/events.py
      - src/advcomm/report/figures.py
      - src/advcomm/report/headline.py
      - src/advcomm/report/csv_input.py
      - src/advcomm/report/defences.py
      - src/advcomm/report/defences_figure.py
      - src/advcomm/report/defences_text.py
      - src/advcomm/report/message_worth.py
      - src/advcomm/report/over_seeds.py
      - src/advcomm/report/plots.py
      - src/advcomm/report/tables.py
      - src/advcomm/report/thesis_numbering.py
      - src/advcomm/report/verdicts
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/seed_layout.py
      - src/advcomm/tracking.py
      - src/advcomm/validation.py
      - reference/thesis_tables.csv
      - reference/thesis_verdicts.csv
      - reports/scenarios
    params:
      - seeds
      - device
      - agents.types
      - defences
      - scenarios
    outs:
      - reports/tables:
          cache: false
      - reports/figures:
          cache: false
      - reports/REPORT.md:
          cache: false
    metrics:   # what `dvc metrics show` and `dvc exp show` print: the run's headline
      - reports/metrics/headline.json:
          cache: false

  animations:
    foreach: ${scenarios}
    do:
      cmd: python stages/animations.py --rollouts data/${key}/rollouts --out reports/animations/${key}
      deps:
        - stages/animations.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/messages
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/report/__init__.py
        - src/advcomm/report/animation.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/seed_layout.py
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/rollouts
      params:
        - seeds
      outs:
        - reports/animations/${key}:
            cache: false
