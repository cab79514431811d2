# The transport test's runs: short (a 500-step warm-up, so that SAC's and CEM-SAC's updates run
# in a 3000-step budget) and otherwise each algorithm's reference_code configuration.
warmup_steps: 500
# and CEM-TD3's actors learn from step 500 on (its reference_code default: 10000)
td3_start_steps: 500
