# Trainer overrides for the example robot WheeledCart-v0 (mujoco_env_server's
# models/examples/wheeled_cart.yaml), loaded with config:= (a task file's task has no
# config/tasks/ file). A small task: 250-step episodes, 9 observations, 2 actions, so small
# networks, a short warm-up and short actor training segments; CEM-SAC reaches about 500 (full
# torque) within about 10k steps (docs/results/wheeled_cart/README.md).
hidden: [64, 64]
warmup_steps: 1000
actor_step_budget: 500
eval_episodes: 5
