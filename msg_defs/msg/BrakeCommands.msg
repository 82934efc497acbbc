# All brake commands of one case (SPEC.md section 4), published by driver_model.
# One entry per (FOV, trigger TTC, reaction time) in grid order (FOV outer, reaction inner);
# every array has that length (a table of columns rather than BrakeCommand[], for speed).

std_msgs/Header header
string case_id
float64[] fov_deg
float64[] trigger_ttc_s
# Driver reaction time DR (s).
float64[] reaction_s
# True where a warning exists; brake_time = warning_time + reaction_s is then valid.
bool[] has_brake_time
float64[] brake_time
# Deceleration commanded from brake_time (m/s^2, positive).
float64[] deceleration
# True where the counterfactual braking applies (reason empty).
bool[] applies
# Empty where it applies, else "not_detected", "brake_after_impact" or "original_brake_earlier".
string[] reason
