# A GA generation, all clans.

std_msgs/Header header
string run_id
uint32 generation
uint32 generations           # total planned
uint64 attempts_done
uint64 attempts_total
ClanSummary[] clans
