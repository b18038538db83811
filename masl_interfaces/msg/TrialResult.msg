# What a cell reports for one attempt.

uint8 SUCCESS = 0
uint8 TIMEOUT = 1
uint8 FORCE_LIMIT = 2
uint8 SEARCH_EXHAUSTED = 3
uint8 INVALID_PARAMETERS = 4
uint8 ERROR = 5
uint8 BUSY = 6           # not run: the cell's queue was full; send it again later

std_msgs/Header header
string run_id
string trial_id
uint32 repeat_index
uint32 stage_count
string cell_id           # the cell that ran it
string task              # the task it ran
uint64 seed
uint8 outcome            # one of the constants above
float64 time_s           # simulated assembly time, s
float64 mean_force_n     # mean contact force along the tool axis, N
float64 peak_force_n     # peak contact force, N
uint32 stages_completed
float64 wall_time_s      # wall-clock time the cell spent on the attempt, s
string detail            # human-readable reason (always set on failure)
float64[] genes          # the genes as run, echoed
