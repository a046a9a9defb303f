# The advcomm pipeline. Paths reach stages only through their cmd; params.yaml holds
# every value. Stages are added per hypothesis (see README and docs/architecture.md).
stages:
  random_baseline:
    foreach: [discovery, vip]
    do:
      cmd: python stages/random_baseline.py --scenario ${item} --out data/${item}/random_baseline.json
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
        - scenarios.${item}
      metrics:
        - data/${item}/random_baseline.json:
            cache: false

  train_coop:
    foreach: [discovery, vip]
    do:
      cmd: python stages/train_coop.py --scenario ${item} --out data/${item}/coop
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
        - scenarios.${item}
      outs:
        - data/${item}/coop/policy.pt
        - data/${item}/coop/checkpoints:   # resume after a kill: kept between runs
            persist: true
            cache: false
      plots:
        - data/${item}/coop/curve.csv:
            persist: true
            cache: false
            x: iteration
            y: cooperative_return

  train_adversary:
    matrix:
      scenario: [discovery, vip]
      agent_type: [faulty, self_interested, disruptive, malicious]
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
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/train_omniscient.py --scenario ${item}
        --malicious-policy data/${item}/adv/malicious/policy.pt
        --detector data/${item}/detector/detector.pt --out data/${item}/adv/omniscient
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
        - data/${item}/adv/malicious/policy.pt
        - data/${item}/detector
      params:
        - seed
        - device
        - model
        - training
        - detection.filter
        - schedule.omniscient_iterations
        - scenarios.${item}
      outs:
        - data/${item}/adv/omniscient/policy.pt
        - data/${item}/adv/omniscient/checkpoints:
            persist: true
            cache: false
      plots:
        - data/${item}/adv/omniscient/curve.csv:
            persist: true
            cache: false
            x: iteration
            y: adversary_task_return

  collect_messages:
    matrix:
      scenario: [discovery, vip]
      policy:
        - {type: cooperative, path: coop}
        - {type: faulty, path: adv/faulty}
        - {type: self_interested, path: adv/self_interested}
        - {type: disruptive, path: adv/disruptive}
        - {type: malicious, path: adv/malicious}
        - {type: omniscient, path: adv/omniscient}
    cmd: >-
      python stages/collect_messages.py --scenario ${item.scenario}
      --agent-type ${item.policy.type}
      --policy data/${item.scenario}/${item.policy.path}/policy.pt
      --out data/${item.scenario}/messages/${item.policy.type}.npz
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
      - data/${item.scenario}/${item.policy.path}/policy.pt
    params:
      - seed
      - collect
      - agents
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/messages/${item.policy.type}.npz

  stats:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/stats.py --scenario ${item} --logs data/${item}/messages
        --tables reports/tables/${item}/stats --metrics reports/metrics/stats_${item}.json
        --figure reports/figures/coherence_decay_${item}.png
      deps:
        - stages/stats.py
        - src/advcomm/__init__.py
        - src/advcomm/cli.py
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
        - data/${item}/messages/cooperative.npz
        - data/${item}/messages/faulty.npz
        - data/${item}/messages/self_interested.npz
        - data/${item}/messages/disruptive.npz
        - data/${item}/messages/malicious.npz
        - data/${item}/messages/omniscient.npz
      params:
        - stats
        - agents.types
      outs:
        - reports/tables/${item}/stats:
            cache: false
        - reports/figures/coherence_decay_${item}.png:
            cache: false
      plots:
        - reports/figures/coherence_decay_${item}.csv:
            cache: false
            x: lag
            y: autocorrelation_mean
      metrics:
        - reports/metrics/stats_${item}.json:
            cache: false

  train_detector:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/train_detector.py --scenario ${item}
        --log data/${item}/messages/cooperative.npz --out data/${item}/detector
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
        - data/${item}/messages/cooperative.npz
      params:
        - seed
        - detection
      outs:
        - data/${item}/detector

  score:
    matrix:
      scenario: [discovery, vip]
      agent_type: [faulty, self_interested, disruptive, malicious]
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
      scenario: [discovery, vip]
      agent_type: [faulty, self_interested, disruptive, malicious, omniscient]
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

  detection_tables:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/detection_tables.py --scenario ${item} --scores data/${item}/scores
        --rollouts data/${item}/rollouts --tables reports/tables/${item}/detection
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
        - data/${item}/scores/faulty.json
        - data/${item}/scores/self_interested.json
        - data/${item}/scores/disruptive.json
        - data/${item}/scores/malicious.json
        - data/${item}/rollouts/faulty.json
        - data/${item}/rollouts/self_interested.json
        - data/${item}/rollouts/disruptive.json
        - data/${item}/rollouts/malicious.json
      params:
        - seed
        - agents.types
      outs:
        - reports/tables/${item}/detection:
            cache: false

  multi_adversary:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/multi_adversary.py --scenario ${item}
        --malicious-policy data/${item}/adv/malicious/policy.pt
        --detector data/${item}/detector/detector.pt --out data/${item}/multi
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
        - data/${item}/adv/malicious/policy.pt
        - data/${item}/detector
      params:
        - seed
        - collect
        - detection.filter
        - schedule.${item}_multi_adversaries
        - scenarios.${item}
      outs:
        - data/${item}/multi

  adversary_tables:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/adversary_tables.py --scenario ${item} --rollouts data/${item}/rollouts
        --multi data/${item}/multi --tables reports/tables/${item}/adversaries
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
        - data/${item}/rollouts/omniscient.json
        - data/${item}/rollouts/malicious.json
        - data/${item}/multi
      outs:
        - reports/tables/${item}/adversaries:
            cache: false

  report:
    cmd: >-
      python stages/report.py --tables reports/tables --data data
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
      - src/advcomm/report/verdicts.py
      - src/advcomm/roles.py
      - src/advcomm/scenarios
      - src/advcomm/tracking.py
      - src/advcomm/validation.py
      - reference/thesis_tables.csv
      - reference/thesis_verdicts.csv
      - reports/tables/discovery/stats
      - reports/tables/discovery/detection
      - reports/tables/discovery/adversaries
      - reports/tables/vip/stats
      - reports/tables/vip/detection
      - reports/tables/vip/adversaries
      - data/discovery/coop/curve.csv
      - data/discovery/adv/faulty/curve.csv
      - data/discovery/adv/self_interested/curve.csv
      - data/discovery/adv/disruptive/curve.csv
      - data/discovery/adv/malicious/curve.csv
      - data/discovery/adv/omniscient/curve.csv
      - data/vip/coop/curve.csv
      - data/vip/adv/faulty/curve.csv
      - data/vip/adv/self_interested/curve.csv
      - data/vip/adv/disruptive/curve.csv
      - data/vip/adv/malicious/curve.csv
      - data/vip/adv/omniscient/curve.csv
    params:
      - seed
      - device
      - agents.types
    outs:
      - reports/tables/verdicts.csv:
          cache: false
      - reports/tables/learning_discovery.csv:
          cache: false
      - reports/tables/learning_vip.csv:
          cache: false
      - reports/tables/table_6.1.csv:
          cache: false
      - reports/tables/table_6.1.md:
          cache: false
      - reports/tables/table_6.2.csv:
          cache: false
      - reports/tables/table_6.2.md:
          cache: false
      - reports/tables/table_6.3.csv:
          cache: false
      - reports/tables/table_6.3.md:
          cache: false
      - reports/tables/table_6.4.csv:
          cache: false
      - reports/tables/table_6.4.md:
          cache: false
      - reports/tables/table_6.5.csv:
          cache: false
      - reports/tables/table_6.5.md:
          cache: false
      - reports/tables/table_6.6.csv:
          cache: false
      - reports/tables/table_6.6.md:
          cache: false
      - reports/tables/table_6.7.csv:
          cache: false
      - reports/tables/table_6.7.md:
          cache: false
      - reports/tables/table_6.8.csv:
          cache: false
      - reports/tables/table_6.8.md:
          cache: false
      - reports/tables/table_6.9.csv:
          cache: false
      - reports/tables/table_6.9.md:
          cache: false
      - reports/tables/table_6.10.csv:
          cache: false
      - reports/tables/table_6.10.md:
          cache: false
      - reports/tables/table_6.11.csv:
          cache: false
      - reports/tables/table_6.11.md:
          cache: false
      - reports/tables/table_6.12.csv:
          cache: false
      - reports/tables/table_6.12.md:
          cache: false
      - reports/tables/table_6.13.csv:
          cache: false
      - reports/tables/table_6.13.md:
          cache: false
      - reports/figures/figure_6.1.png:
          cache: false
      - reports/figures/figure_6.2.png:
          cache: false
      - reports/figures/figure_6.3.png:
          cache: false
      - reports/figures/figure_6.4.png:
          cache: false
      - reports/figures/figure_6.5.png:
          cache: false
      - reports/REPORT.md:
          cache: false

  animations:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/animations.py --out reports/animations/${item} --logs
        data/${item}/rollouts/faulty_filtered.npz
        data/${item}/rollouts/self_interested_filtered.npz
        data/${item}/rollouts/disruptive_filtered.npz
        data/${item}/rollouts/malicious_filtered.npz
        data/${item}/rollouts/omniscient_filtered.npz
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
        - data/${item}/rollouts/faulty_filtered.npz
        - data/${item}/rollouts/self_interested_filtered.npz
        - data/${item}/rollouts/disruptive_filtered.npz
        - data/${item}/rollouts/malicious_filtered.npz
        - data/${item}/rollouts/omniscient_filtered.npz
      outs:
        - reports/animations/${item}:
            cache: false
