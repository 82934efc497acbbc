# All FCW decisions of one case (every FOV x trigger), published by the fcw node.

std_msgs/Header header
string case_id
Warning[] warnings
