# One clan after one generation: its winner (the next generation's parent).

uint32 clan
float64 parent_mean_score    # Eq. (3), mean over the winner's repeats
float64 parent_mean_time_s   # mean assembly time of the winner's repeats (failure = t_max), s
float64 parent_success_rate  # fraction of the winner's repeats that succeeded
bool child_took_over         # s in Eq. (2): a child beat the parent
float64[] sigma              # the clan's mutation spread for the next generation, Eq. (2)
float64[] parent_genes       # the next generation's parent
string selection             # how the children were chosen (model notes, fallbacks)
