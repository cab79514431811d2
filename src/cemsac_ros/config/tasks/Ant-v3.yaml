# Per-task overrides for Ant-v3, loaded after the algorithm's file. The paper runs one
# configuration on every task (its Table II) with a budget of 1e6 interaction steps, so nothing
# is overridden here; add keys of the algorithm files to change them for this task only.
{}
