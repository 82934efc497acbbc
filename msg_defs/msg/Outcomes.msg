# Every outcome of one case over the parameter grid, published by the evaluator on /fcw/outcomes.

std_msgs/Header header
string case_id
string scenario
float64 weight
# False when the case could not be simulated (malformed scenario); error then says why.
bool valid
string error
Outcome[] outcomes
