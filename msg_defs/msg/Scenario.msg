# One reconstructed car-to-cyclist accident (one case), published once per case by case_player.

# header.stamp: publication time; header.frame_id: world frame of the poses (default "map").
std_msgs/Header header
# Unique case identifier.
string case_id
# Scenario class: CN, CF, L, TL, TR, OTHER, or UNKNOWN (to be classified).
string scenario
# Case weight for weighted rates (> 0, default 1.0).
float64 weight
# True when the driver braked in the original accident; then original_brake_time is the onset (s).
bool has_original_brake
float64 original_brake_time
# The car and the cyclist on the common time grid.
AgentTrack car
AgentTrack cyclist
# Static sight obstructions.
Occluder[] occluders
# Where the case comes from, e.g. "synthetic paper-like population" or a file name.
string source
# Index of this case in the run (0-based) and the number of cases the player will publish.
uint32 index
uint32 count
