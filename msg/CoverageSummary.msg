# A drone's coverage map of the search region, shared with the other drones (coverage search mode, issue 14).
# The seen cells are packed bits over a box of the grid anchored at the world origin: cell (i, j) has its centre at
# ((i + 0.5) cell_size, (j + 0.5) cell_size); bit k (np.packbits order) is cell (origin_i + k // size_j,
# origin_j + k % size_j).
std_msgs/Header header          # stamp = summary time; frame_id = shared world frame
string uav_name                 # drone sharing its map (its own marks merged with what it received)
uint32 epoch                    # plan version: counts region and live-team changes; the team shows the highest
string[] team                   # sorted names of the live team the current partition was made for
float64 cell_size               # [m] side of a grid cell
int32 origin_i                  # grid index of the box's first cell along x
int32 origin_j                  # grid index of the box's first cell along y
uint32 size_i                   # box size in cells along x
uint32 size_j                   # box size in cells along y
uint8[] seen                    # packed bits of the seen cells, (size_i * size_j + 7) / 8 bytes
float64 coverage_fraction       # share of the region's cells seen, in [0, 1]
float64 region_area             # [m^2] area of the search region (clipped to the safety area)
bool complete                   # coverage_fraction reached the search's threshold
bool anchored                   # the drone has an anchor (it has flown under a plan): the three fields below
uint32 anchor_plan              # the plan the anchor is for: identity of its region and live team (the same on all)
float64 anchor_x                # [m] where the drone was when it adopted that plan; the team assigns the parts to
float64 anchor_y                # [m]   the drones by their anchors once it holds every live member's
