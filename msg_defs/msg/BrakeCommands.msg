# All brake commands of one case (every FOV x trigger x reaction), published by driver_model.

std_msgs/Header header
string case_id
BrakeCommand[] commands
