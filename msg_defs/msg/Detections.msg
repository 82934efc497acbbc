# All detection series of one case, one per configured FOV, published by the sensor node.

std_msgs/Header header
string case_id
# Time grid of the series (s), the case's car.t.
float64[] t
DetectionSeries[] series
