# The last message of a run bag (topic /cemsac/run_end): why and where the run stopped.
#
# finished: true when the interaction budget was reached; false when the run was stopped early
#   (SIGINT, an error); a bag without this message was killed (SIGKILL) or is still recording.
# reason: "budget_reached", "interrupted", "error: ...".
Header header
bool finished
string reason
uint64 total_steps
uint32 generation
float64 wall_time
