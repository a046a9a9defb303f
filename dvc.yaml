# The advcomm pipeline. Paths reach stages only through their cmd; params.yaml holds
# every value. Stages loop over params.yaml: `foreach: ${scenarios}` gives one stage per
# scenario section (`${key}`), the matrices cross them with `agents.types`, so a scenario
# section or an agent type added there adds its stages here unedited. A stage that reads
# a whole family depends on its folder (data/<s>/messages, .../rollouts, reports/scenarios).
# See README and docs/architecture.md.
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
        - seed
        - check
        - scenarios.${key}
      metrics:
        - data/${key}/random_baseline.json:
            cache: false

  train_coop:
    foreach: ${scenarios}
    do:
      cmd: python stages/train_coop.py --scenario ${key} --out data/${key}/coop
      deps:
        - stages/train_coop.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
      params:
        - seed
        - device
        - model
        - training
        - schedule.cooperative_iterations
        - scenarios.${key}
      outs:
        - data/${key}/coop/policy.pt
        - data/${key}/coop/checkpoints:   # resume after a kill: kept between runs
            persist: true
            cache: false
      plots:
        - data/${key}/coop/curve.csv:
            persist: true
            cache: false
            x: iteration
            y: cooperative_return

  train_adversary:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/train_adversary.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --coop-policy data/${item.scenario}/coop/policy.pt
      --out data/${item.scenario}/adv/${item.agent_type}
    deps:
      - stages/train_adversary.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/coop/policy.pt
    params:
      - seed
      - device
      - model
      - training
      - agents
      - schedule.adversary_iterations
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/adv/${item.agent_type}/policy.pt
      - data/${item.scenario}/adv/${item.agent_type}/checkpoints:
          persist: true
          cache: false
    plots:
      - data/${item.scenario}/adv/${item.agent_type}/curve.csv:
          persist: true
          cache: false
          x: iteration
          y: adversary_task_return

  train_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_omniscient.py --scenario ${key}
        --malicious-policy data/${key}/adv/malicious/policy.pt
        --detector data/${key}/detector/detector.pt --out data/${key}/adv/omniscient
      deps:
        - stages/train_omniscient.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/malicious/policy.pt
        - data/${key}/detector
      params:
        - seed
        - device
        - model
        - training
        - detection.filter
        - schedule.omniscient_iterations
        - scenarios.${key}
      outs:
        - data/${key}/adv/omniscient/policy.pt
        - data/${key}/adv/omniscient/checkpoints:
            persist: true
            cache: false
      plots:
        - data/${key}/adv/omniscient/curve.csv:
            persist: true
            cache: false
            x: iteration
            y: adversary_task_return

  collect_cooperative:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/collect_messages.py --scenario ${key} --agent-type cooperative
        --policy data/${key}/coop/policy.pt --out data/${key}/messages/cooperative.npz
      deps:
        - stages/collect_messages.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/coop/policy.pt
      params:
        - seed
        - collect
        - agents
        - scenarios.${key}
      outs:
        - data/${key}/messages/cooperative.npz

  collect_messages:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/collect_messages.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --policy data/${item.scenario}/adv/${item.agent_type}/policy.pt
      --out data/${item.scenario}/messages/${item.agent_type}.npz
    deps:
      - stages/collect_messages.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/models
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/rollouts
      - src/advcomm/scenarios
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/adv/${item.agent_type}/policy.pt
    params:
      - seed
      - collect
      - agents
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/messages/${item.agent_type}.npz

  collect_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/collect_messages.py --scenario ${key} --agent-type omniscient
        --policy data/${key}/adv/omniscient/policy.pt --out data/${key}/messages/omniscient.npz
      deps:
        - stages/collect_messages.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/keys.py
        - src/advcomm/messages
        - src/advcomm/models
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/rollouts
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/omniscient/policy.pt
      params:
        - seed
        - collect
        - agents
        - scenarios.${key}
      outs:
        - data/${key}/messages/omniscient.npz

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
        - src/advcomm/evaluation/roles.py
        - src/advcomm/messages
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/report/__init__.py
        - src/advcomm/report/plots.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/stats
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/messages
      params:
        - stats
        - agents.types
      outs:
        - reports/scenarios/${key}/stats:
            cache: false
        - reports/scenarios/${key}/coherence_decay.png:
            cache: false
      plots:
        - reports/scenarios/${key}/coherence_decay.csv:
            cache: false
            x: lag
            y: autocorrelation_mean
      metrics:
        - reports/metrics/stats_${key}.json:
            cache: false

  train_detector:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/train_detector.py --scenario ${key}
        --log data/${key}/messages/cooperative.npz --out data/${key}/detector
      deps:
        - stages/train_detector.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/detection
        - src/advcomm/devices.py
        - src/advcomm/messages
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/messages/cooperative.npz
      params:
        - seed
        - detection
      outs:
        - data/${key}/detector

  score:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/score.py --agent-type ${item.agent_type}
      --log data/${item.scenario}/messages/${item.agent_type}.npz
      --detectors data/${item.scenario}/detector
      --out data/${item.scenario}/scores/${item.agent_type}.json
    deps:
      - stages/score.py
      - src/advcomm/__init__.py
      - src/advcomm/cli.py
      - src/advcomm/comms/__init__.py
      - src/advcomm/comms/filter.py
      - src/advcomm/comms/graph.py
      - src/advcomm/detection
      - src/advcomm/devices.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/detection.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/keys.py
      - src/advcomm/messages
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/tracking.py
      - src/advcomm/validation.py
      - data/${item.scenario}/detector
      - data/${item.scenario}/messages/${item.agent_type}.npz
    params:
      - detection.filter
    outs:
      - data/${item.scenario}/scores/${item.agent_type}.json

  filtered_rollouts:
    matrix:
      scenario: ${scenarios}
      agent_type: ${agents.types}
    cmd: >-
      python stages/filtered_rollouts.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --policy data/${item.scenario}/adv/${item.agent_type}/policy.pt
      --detector data/${item.scenario}/detector/detector.pt
      --unfiltered data/${item.scenario}/messages/${item.agent_type}.npz
      --out-log data/${item.scenario}/rollouts/${item.agent_type}_filtered.npz
      --out data/${item.scenario}/rollouts/${item.agent_type}.json
    deps:
      - stages/filtered_rollouts.py
      - src/advcomm/__init__.py
      - src/advcomm/agents
      - src/advcomm/cli.py
      - src/advcomm/comms
      - src/advcomm/detection
      - src/advcomm/devices.py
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
      - src/advcomm/tracking.py
      - src/advcomm/training
      - src/advcomm/validation.py
      - data/${item.scenario}/adv/${item.agent_type}/policy.pt
      - data/${item.scenario}/detector
      - data/${item.scenario}/messages/${item.agent_type}.npz
    params:
      - seed
      - collect
      - agents
      - detection.filter
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/rollouts/${item.agent_type}_filtered.npz
      - data/${item.scenario}/rollouts/${item.agent_type}.json

  filtered_omniscient:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/filtered_rollouts.py --scenario ${key} --agent-type omniscient
        --policy data/${key}/adv/omniscient/policy.pt
        --detector data/${key}/detector/detector.pt
        --unfiltered data/${key}/messages/omniscient.npz
        --out-log data/${key}/rollouts/omniscient_filtered.npz
        --out data/${key}/rollouts/omniscient.json
      deps:
        - stages/filtered_rollouts.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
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
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/omniscient/policy.pt
        - data/${key}/detector
        - data/${key}/messages/omniscient.npz
      params:
        - seed
        - collect
        - agents
        - detection.filter
        - scenarios.${key}
      outs:
        - data/${key}/rollouts/omniscient_filtered.npz
        - data/${key}/rollouts/omniscient.json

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
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/scores
        - data/${key}/rollouts
      params:
        - seed
        - agents.types
      outs:
        - reports/scenarios/${key}/detection:
            cache: false

  multi_adversary:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/multi_adversary.py --scenario ${key}
        --malicious-policy data/${key}/adv/malicious/policy.pt
        --detector data/${key}/detector/detector.pt --out data/${key}/multi
      deps:
        - stages/multi_adversary.py
        - src/advcomm/__init__.py
        - src/advcomm/agents
        - src/advcomm/cli.py
        - src/advcomm/comms
        - src/advcomm/detection
        - src/advcomm/devices.py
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
        - src/advcomm/tracking.py
        - src/advcomm/training
        - src/advcomm/validation.py
        - data/${key}/adv/malicious/policy.pt
        - data/${key}/detector
      params:
        - seed
        - collect
        - detection.filter
        - scenarios.${key}
      outs:
        - data/${key}/multi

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
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/rollouts
        - data/${key}/multi
      outs:
        - reports/scenarios/${key}/adversaries:
            cache: false

  learning:
    foreach: ${scenarios}
    do:
      cmd: >-
        python stages/learning.py --scenario ${key} --data data
        --out reports/scenarios/${key}/learning
      deps:
        - stages/learning.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
        - src/advcomm/evaluation/__init__.py
        - src/advcomm/evaluation/roles.py
        - src/advcomm/evaluation/tables.py
        - src/advcomm/params.py
        - src/advcomm/registries.py
        - src/advcomm/report/__init__.py
        - src/advcomm/report/verdicts.py
        - src/advcomm/roles.py
        - src/advcomm/scenarios
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/coop/curve.csv
        - data/${key}/adv
      params:
        - agents.types
      outs:
        - reports/scenarios/${key}/learning:
            cache: false

  report:
    cmd: >-
      python stages/report.py --scenarios reports/scenarios
      --reference reference/thesis_tables.csv --thesis-verdicts reference/thesis_verdicts.csv
      --out reports
    deps:
      - stages/report.py
      - src/advcomm/__init__.py
      - src/advcomm/cli.py
      - src/advcomm/devices.py
      - src/advcomm/evaluation/__init__.py
      - src/advcomm/evaluation/roles.py
      - src/advcomm/evaluation/tables.py
      - src/advcomm/params.py
      - src/advcomm/registries.py
      - src/advcomm/report/__init__.py
      - src/advcomm/report/document.py
      - src/advcomm/report/figures.py
      - src/advcomm/report/plots.py
      - src/advcomm/report/tables.py
      - src/advcomm/report/thesis_numbering.py
      - src/advcomm/report/verdicts.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/tracking.py
      - src/advcomm/validation.py
      - reference/thesis_tables.csv
      - reference/thesis_verdicts.csv
      - reports/scenarios
    params:
      - seed
      - device
      - agents.types
      - scenarios
    outs:
      - reports/tables:
          cache: false
      - reports/figures:
          cache: false
      - reports/REPORT.md:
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
        - src/advcomm/tracking.py
        - src/advcomm/validation.py
        - data/${key}/rollouts
      outs:
        - reports/animations/${key}:
            cache: false
