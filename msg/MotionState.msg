# The complete, explicit motion state of one drone's MotionOptimizer (published on change and at 1 Hz).
uint8 MODE_SEARCHING = 0
uint8 MODE_FORM_FORMATION = 1
std_msgs/Header header          # stamp = state time; frame_id = shared world frame
string uav_name
uint8 mode                      # MODE_SEARCHING or MODE_FORM_FORMATION
bool motion_enabled             # references are sent to the control manager only while true
bool ignore_detections          # searching: true keeps the circle, false flies over what the own camera sees
bool recording_centroid         # true: search-circle centre := mean of the drones' positions every tick
bool automatic_search           # true: the searching circle advances at constant linear speed
geometry_msgs/Point search_center  # [m] centre of the searching circle
float64 search_radius           # [m] radius of the searching circle
int32 slot_index                # own slot, -1 = none
geometry_msgs/Point goal        # [m] current goal of the optimiser (slot position)
geometry_msgs/Point last_reference  # [m] last reference sent to the control manager (NaN before the first)
bool last_reference_accepted    # answer of the control manager to the last reference
float64 cost                    # total cost at the last iterate
string[] cost_term_names
float64[] cost_terms            # value of each cost term, same order as cost_term_names
uint32 tick_failures            # control ticks that raised (each sent nothing: the last safe reference holds)
uint32 consecutive_tick_failures  # in a row; at failsafe/max_tick_failures motion goes off and hover is called
uint32 callback_failures        # other callbacks and timers that raised (the message was dropped)
uint32 failsafe_hovers          # times the failsafe switched motion off and called control_manager/hover
string last_error               # the last exception or refused input caught ('' = none)
string hold_reason              # why no reference is sent although motion is on ('' = references are sent)
string last_reconfigure         # the last dynamic_reconfigure change or refusal and its reason ('' = none)
string motion_off_reason        # why the drone switched its motion off itself ('' = it did not; cleared when motion goes on)
