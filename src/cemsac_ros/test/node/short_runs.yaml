# The node tests that run CEM-SAC (reference_code) to a small budget test resume, interruption
# and faults, not the budget rule: they keep the run as short as it was before reference_code
# finished its last generation (budget_rule) and switched updates at 0.1 x budget (CI time).
budget_rule: cut_generation
late_trigger: never
