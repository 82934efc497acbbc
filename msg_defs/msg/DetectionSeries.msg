# The sensor's verdict on every sample of a case for one sensor configuration (SPEC.md section 2).
# Arrays are aligned with the case time grid (the scenario's car.t).

# Half-angle of the field of view (deg): 50 means a 100 deg cone.
float64 fov_deg
# Sensor range (m).
float64 range_m
# Mount position on the car, car frame (m): forward, left of the geometric centre.
float64 mount_x
float64 mount_y
# "centre" or "any_point" (centre and four corners of the cyclist box).
string visibility
# Per sample: cyclist within range, within the cone, line of sight blocked, and detected.
bool[] in_range
bool[] in_fov
bool[] occluded
bool[] detected
# Time of the first detected sample (s), valid only when ever_detected.
bool ever_detected
float64 first_detection_time
