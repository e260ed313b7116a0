site_name: uav-terrain-gym
site_description: 3D UAV path planning over real terrain, classical and learned
docs_dir: docs
site_dir: build/site  # build/ is git-ignored
strict: true
exclude_docs: |
  hooks/
  snippets/
hooks:
  - docs/hooks/pages.py

theme:
  name: material
  font: false  # no web fonts fetched (the build and the pages work offline)
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    scheme: default

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.inlinehilite
  - pymdownx.snippets:  # the headline numbers: docs/snippets/headline.md, included by the home and comparison pages
      base_path: [docs/snippets, .]  # and the worked example of docs/guide/add-an-effect.md
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true

validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: warn

nav:
  - Home: index.md
  - World model: world.md
  - Gymnasium environments: envs.md
  - Planners:
      - planners/index.md
      - Search (ISAA, A*): planners/search.md
      - Ant colony (EACO-CSI): planners/aco.md
      - Fluid flow and G-FCNN: planners/fluid.md
      - OMPL: planners/ompl.md
  - Agents and training: agents.md
  - Benchmark (uav-compare): benchmark.md
  - Interop (export, HTML): interop.md
  - Decisions where the papers are ambiguous: decisions.md
  - Results:
      - results/index.md
      - Planners and agents compared: results/benchmark.md
      - Agents on held-out tiles and in drifting weather: results/agents.md
      - "Planners and agents in wind": results/wind.md
      - "How ppo-wind was trained": results/ppo-wind.md
      - "How ppo-wind-s3 was trained": results/ppo-wind-s3.md
      - "How ppo-wind-col-strong was trained": results/ppo-wind-col-strong.md
      - "How ppo-wind-col-shielded was trained": results/ppo-wind-col-shielded.md
      - "How ppo-sensor was trained": results/ppo-sensor.md
      - "How maskable-ppo-isaa-sensor was trained": results/mppo-isaa-sensor.md
      - "What shaping and warm starts buy": results/shaping-study.md
      - Training speed against CartPole: results/training.md
      - Training speed by PPO layout: results/training_sweep.md
      - Training speed in wind: results/training_wind.md
      - Planning on any DEM, in bounded memory: results/resolution.md
      - The fluid planner over mountains: results/fluid.md
      - Experiment log:
          - results/experiment-log.md
          - "Two-DEM recipe on the native layout (stopped)": results/recipe.md
          - "ppo-7dem: no sensor (not selected)": results/ppo-7dem.md
          - "ppo-7dem-sensor: 3M steps (not selected)": results/ppo-7dem-sensor.md
          - "maskable-ppo-7dem (stopped)": results/mppo-7dem.md
          - "mppo-exact: exact expert (not shipped)": results/mppo-exact.md
          - "mppo-moves: move sensor (not shipped)": results/mppo-moves.md
          - "mppo-isaa: no dead-end masks (superseded)": results/mppo-isaa.md
          - "ppo-wind-col: 0-15 m/s (not shipped)": results/ppo-wind-col.md
          - "ppo-wind-col-strong-s4: seed 4 (a replication)": results/ppo-wind-col-strong-s4.md
          - "ppo-wind-col-steep: more steep windows (not shipped)": results/ppo-wind-col-steep.md
          - "ppo-wind-col-isaa: a climb-aware sensor (not shipped)": results/ppo-wind-col-isaa.md
          - "ppo-wind-climb: the climb sensor (an experiment)": results/ppo-wind-climb.md
          - "ppo-wind-ctg: DAgger on ISAA's field pursued (an experiment)": results/ppo-wind-ctg.md
          - "ppo-wind-ctg-many: five times the cloning data (an experiment)": results/ppo-wind-ctg-many.md
          - "ppo-wind-col-decay: a decaying learning rate (an experiment)": results/ppo-wind-col-decay.md
          - "ppo-wind-col-g995: the discount 0.995 (an experiment)": results/ppo-wind-col-g995.md
          - "ppo-wind-col-tune: col-strong fine-tuned (an experiment)": results/ppo-wind-col-tune.md
          - "ppo-wind-col-mixed: the shield in half the envs (picked, not confirmed)": results/ppo-wind-col-mixed.md
          - "ppo-wind-col-mixed-b: from col-shielded (an experiment)": results/ppo-wind-col-mixed-b.md
          - "ppo-wind-col-mixed-c: the shield in a quarter (an experiment)": results/ppo-wind-col-mixed-c.md
          - "ppo-wind-col-mixed-d: seed 4 (an experiment)": results/ppo-wind-col-mixed-d.md
          - "ppo-wind-col-mixed-e: mixed fine-tuned on (an experiment)": results/ppo-wind-col-mixed-e.md
          - "ppo-wind-col-mixed-f: the shield in three quarters (an experiment)": results/ppo-wind-col-mixed-f.md
          - "ppo-wind-col-mixed-h: 10M steps (an experiment)": results/ppo-wind-col-mixed-h.md
          - "ppo-wind-col-mode: the mix with the shield sensor (an experiment)": results/ppo-wind-col-mode.md
          - "ppo-wind-col-mode-b: the sensor, from col-shielded (an experiment)": results/ppo-wind-col-mode-b.md
          - "ppo-wind-col-mode-c: mode-b fine-tuned on (an experiment)": results/ppo-wind-col-mode-c.md
          - "ppo-wind-col-mode-d: the sensor, 10M steps (an experiment)": results/ppo-wind-col-mode-d.md
          - "ppo-wind-col-mode-e: the sensor, a quarter shielded (picked, not confirmed)": results/ppo-wind-col-mode-e.md
          - "ppo-wind-col-mode-f: the sensor, learning rate 3e-4 (an experiment)": results/ppo-wind-col-mode-f.md
          - "ppo-wind-col-mode-g: the sensor, 37.5 % shielded (an experiment)": results/ppo-wind-col-mode-g.md
          - "ppo-wind-col-mode-h: mode-e with seed 5 (picked, not confirmed)": results/ppo-wind-col-mode-h.md
          - "ppo-wind-col-mode-i: the shield anchor, weight 1 (an experiment)": results/ppo-wind-col-mode-i.md
          - "ppo-wind-col-mode-j: the shield anchor, weight 0.1 (an experiment)": results/ppo-wind-col-mode-j.md
          - "ppo-wind-col-mode-k: the shield anchor, weight 0.03 (an experiment)": results/ppo-wind-col-mode-k.md
          - "ppo-wind-col-mode-l: one first layer per shield mode (an experiment)": results/ppo-wind-col-mode-l.md
          - "ppo-wind-col-mode-m: per-mode first layer, anchor 1 (an experiment)": results/ppo-wind-col-mode-m.md
          - "ppo-wind-col-mode-n: per-mode first layer, anchor 0.1 (an experiment)": results/ppo-wind-col-mode-n.md
          - "ppo-wind-col-mode-o: per-mode first layer, an eighth shielded (an experiment)": results/ppo-wind-col-mode-o.md
          - "ppo-wind-col-mode-p: mode-o's recipe, 8M steps (an experiment)": results/ppo-wind-col-mode-p.md
          - "ppo-wind-col-mode-q: mode-e with the rugged tiles drawn more (an experiment)": results/ppo-wind-col-mode-q.md
          - "ppo-wind-col-mode-s: mode-e with the shield penalty 10 (round 13)": results/ppo-wind-col-mode-s.md
          - "ppo-wind-col-mode-t: mode-e with the shield penalty 30 (round 13)": results/ppo-wind-col-mode-t.md
          - "ppo-wind-col-mode-u: mode-e with the crash penalty 300 (round 14)": results/ppo-wind-col-mode-u.md
          - "ppo-wind-col-mode-v: mode-e with the crash penalty 1000 (round 14)": results/ppo-wind-col-mode-v.md
          - "ppo-wind-col-mode-w: mode-v trained 10M steps longer (round 15)": results/ppo-wind-col-mode-w.md
          - "maskable-ppo-isaa-wind: the discrete agent trained in wind (an experiment)": results/mppo-isaa-wind.md
  - Guides:
      - Add an environmental effect: guide/add-an-effect.md
  - Architecture: architecture.md
  - API reference:
      - api/index.md
      - World model: api/world.md
      - Input and output: api/io.md
      - Environments: api/envs.md
      - Pictures: api/viz.md
      - Planners: api/planners.md
      - Agents: api/agents.md
