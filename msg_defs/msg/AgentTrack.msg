# The sampled motion of one road user (car or cyclist) over a whole case.
# All arrays have the same length and share the time grid of the case
# (SPEC.md section 1: dt = 0.01 s, last sample at t = 0, the first contact).
# World frame: x east, y north (ENU), yaw counter-clockwise from +x.

# Length of the bounding box along its heading (m).
float64 length
# Width of the bounding box (m).
float64 width
# Sample times relative to the original first contact (s); pre-crash times are negative.
float64[] t
# Position of the centre of the bounding box (m).
float64[] x
float64[] y
# Heading of the long axis of the box (rad).
float64[] yaw
# Speed along the path (m/s), >= 0.
float64[] speed
