# A GA generation, all clans.

std_msgs/Header header
string run_id
uint32 generation            # counted from 0, as in trial ids (g<generation>-c<clan>-m<member>) and the log
uint32 generations           # total planned
uint64 attempts_done
uint64 attempts_total
ClanSummary[] clans
