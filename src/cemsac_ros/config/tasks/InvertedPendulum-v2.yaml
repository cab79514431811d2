# Per-task overrides for InvertedPendulum-v2, loaded after the algorithm's file. A small task
# for quick runs and tests: SAC and CEM-SAC solve it (return 1000) within about 5k-20k steps,
# so the budget is 25k steps instead of the paper's 1e6; everything else is the algorithm's.
budget: 25000
