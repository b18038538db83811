# One attempt to run on a cell: a gene sequence and the ids that match its result.
# The cell interprets `genes` as `stage_count` chained 20-element stages.

std_msgs/Header header
string run_id            # the GA run this attempt belongs to
string trial_id          # one evaluated gene sequence of the run, e.g. "g3-c1-m7" (generation, clan, member)
uint32 repeat_index      # which of the R repeats of that sequence
uint32 stage_count       # len(genes) / 20
string cell_id           # the cell asked to run it ("" = any cell that hears it)
string task              # the task the sender expects ("" = the cell's own)
uint64 seed              # seed of the start uncertainty of this attempt
float64[] genes          # stage_count * 20 floats, units per docs/genes.md
