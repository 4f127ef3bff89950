"""PPO training, evaluation, comparison, report and the ``mobrob`` CLI.

The only package that imports torch and stable-baselines3 (imported lazily by the modules that
need them, so ``mobrob --help`` is instant):

- :mod:`agents.ppo_config`: rl-baselines3-zoo files (``configs/ppo/``) as a typed config;
  :mod:`agents.zoo_syntax` reads the zoo's Python strings without ``eval``;
- :mod:`agents.train`: ``train(config, run_dir)`` / ``resume(run_dir)`` into ``runs/<name>/``;
  :mod:`agents.episode_terms` logs the reward terms and the localisation error;
- :mod:`agents.suite`: benchmark suites (``configs/benchmark/``): cells and seeds;
- :mod:`agents.policies`: ``load_agent("pid" | "runs/x/model.zip")``;
- :mod:`agents.safety_filter`: the followers' safety stop on PPO's action
  (``mobrob.safety_stop``), in training and evaluation; :mod:`agents.action_init`: a new
  policy's mean action (the ``ActionMeanInit`` callback);
- :mod:`agents.evaluate`: ``evaluate(agent, suite)`` -> per-episode records and metrics;
- :mod:`agents.compare`, :mod:`agents.report`, :mod:`agents.video`: leaderboard, plots, GIF/MP4;
- :mod:`agents.sweep` (sweep files), :mod:`agents.ray_sweep` (Ray Tune trials),
  :mod:`agents.ray_eval` (episodes as Ray tasks), :mod:`agents.ray_train` (several seeds),
  :mod:`agents.ray_runtime` (starting or joining Ray);
- :mod:`agents.cli`: ``mobrob train|eval|compare|sweep|bench|video`` (:mod:`agents.cli_args`:
  the option checks and the path rule).
"""
