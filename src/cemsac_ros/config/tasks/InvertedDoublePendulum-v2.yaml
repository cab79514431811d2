# Per-task overrides for InvertedDoublePendulum-v2, loaded after the algorithm's file. A small
# task (gym's threshold 9100); 100k steps are plenty for SAC-based methods.
budget: 100000
