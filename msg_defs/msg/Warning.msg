# The FCW decision for one FOV and one trigger TTC (SPEC.md section 3).

float64 fov_deg
# Trigger time to collision T (s): the theoretical warning time is t = -T.
float64 trigger_ttc_s
# True when a warning is issued before t = 0; false means not_detected.
bool issued
# Warning time t_w (s, <= 0), valid only when issued.
float64 warning_time
# Delay t_w + T caused by occlusion or the cone (s), valid only when issued.
float64 delay
