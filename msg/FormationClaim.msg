# A drone's claim in the formation, shared with the other drones every control tick.
std_msgs/Header header          # stamp = claim time; frame_id = shared world frame
string uav_name                 # drone making the claim
int32 slot_index                # claimed slot on the formation circle, 0..num_slots-1, -1 = none
uint32 num_slots                # number of slots on the circle (number of drones)
float64 formation_radius        # [m] radius of the circle the slot lies on
float64 search_phase            # [rad] phase of the searching circle, in [0, 2 pi)
geometry_msgs/Point position    # [m] the drone's own position when claiming
geometry_msgs/Point slot_position  # [m] position of the claimed slot
geometry_msgs/Point reference   # [m] the last reference this drone sent (its intent); valid when has_reference
bool has_reference              # false until the drone has sent a reference (then `reference` is all zeros)
