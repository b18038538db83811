# One clan after one generation.

uint32 clan
float64 parent_mean_score    # Eq. (3), mean over the parent's repeats
float64 parent_mean_time_s   # mean assembly time of the parent's repeats, s
float64 parent_success_rate  # fraction of the parent's repeats that succeeded
bool child_took_over         # s in Eq. (2)
float64[] sigma              # the clan's mutation spread for the next generation
float64[] parent_genes       # the next generation's parent
string selection             # how the children were chosen (unassisted, model-ranked, ...)
