# The result of one simulation: one case at one parameter combination (SPEC.md sections 6 and 8).

float64 fov_deg
float64 trigger_ttc_s
float64 reaction_s
# "avoided", "mitigated" or "no_effect".
string outcome
# Empty for avoided and mitigated; else "not_detected", "brake_after_impact",
# "original_brake_earlier" or "no_speed_reduction".
string reason
# Warning and brake onset times (s), each valid only when its has_ flag is true.
bool has_warning_time
float64 warning_time
bool has_brake_time
float64 brake_time
# Original car speed at t = 0, impact speed in the counterfactual, and their difference (m/s).
float64 original_impact_speed
float64 impact_speed
float64 speed_reduction
