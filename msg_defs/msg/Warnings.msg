# All FCW decisions of one case (SPEC.md section 3), published by the fcw node.
# One entry per (FOV, trigger TTC) in grid order (FOV outer, trigger inner); every array has
# that length. A table of columns rather than Warning[]: one Python object per element is
# the main cost of a message in rclpy.

std_msgs/Header header
string case_id
# Half-angle of the field of view of the detections used (deg).
float64[] fov_deg
# Trigger time to collision T (s): the theoretical warning time is t = -T.
float64[] trigger_ttc_s
# True when a warning is issued before t = 0; false means not_detected.
bool[] issued
# Warning time t_w (s, <= 0), valid only where issued.
float64[] warning_time
# Delay t_w + T caused by occlusion or the cone (s), valid only where issued.
float64[] delay
