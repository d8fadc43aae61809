# An office floor of 50 x 50 m from a map_server map (scripts/make_office_map.py writes it):
# corridors 1.5-2.5 m wide, doors 0.9-1.2 m, rooms, an open-plan office with desk islands and
# a meeting room. A sighted route of about 37 m from a south room to the meeting room, through
# four doors: out of the room (1.2 m), a fire door across the north corridor (1.2 m), into the
# open-plan office (1.1 m) and into the meeting room (1.0 m). Unknown map cells (outside the
# building, under desks, a dotted stretch of the south wall) are solid.
name: office
start: [12.0, 18.5, 1.5707963267948966]
goal: [35.9, 40.0]
route:
  - [12.0, 21.6]    # in front of D1
  - [12.0, 24.0]    # in the main corridor
  - [13.25, 24.2]
  - [13.25, 30.6]   # in front of the fire door D2
  - [13.25, 33.4]
  - [13.25, 39.5]   # turning toward D3 in the corridor's middle
  - [13.8, 40.0]    # in front of D3, lined up with it
  - [16.2, 40.0]    # in the open-plan office
  - [32.6, 40.0]    # in front of D4
  - [35.9, 40.0]    # B, in the meeting room
map: office_floor.yaml
