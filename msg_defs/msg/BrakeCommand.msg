# The driver model's response to one warning for one reaction time (SPEC.md section 4).

float64 fov_deg
float64 trigger_ttc_s
# Driver reaction time DR (s).
float64 reaction_s
# True when a warning exists; brake_time = warning_time + reaction_s is then valid.
bool has_brake_time
float64 brake_time
# Deceleration commanded from brake_time (m/s^2, positive).
float64 deceleration
# True when the counterfactual braking applies (reason empty).
bool applies
# Empty when it applies, else "not_detected", "brake_after_impact" or "original_brake_earlier".
string reason
