# A static obstacle that can hide the cyclist from the sensor (SPEC.md section 1).

# Identifier, unique within its case, e.g. "parked-1".
string id
# What it is, e.g. "parked_car", "building", "vegetation", "vehicle".
string kind
# Footprint polygon vertices (m, world frame), in order, not closed; same length, >= 3 points.
float64[] x
float64[] y
