#!/usr/bin/env python3
"""Writes the office floor map of config/worlds/office.yaml: a map_server map (PGM + YAML).

    scripts/make_office_map.py [OUT_DIR]        (default: config/worlds)

A 50 x 50 m floor at 0.05 m per pixel, drawn as a SLAM map looks: white free space, black
walls and furniture, map_saver's grey (205) where nothing was seen (outside the building,
under desks, a dotted stretch of wall where the scan was uncertain). Corridors 1.5, 2.0 and
2.5 m wide; doors 0.9-1.2 m; rooms, an open-plan office with desks and a meeting room.
The sighted route of office.yaml goes through four doors: out of a south room (1.2 m), a fire
door across the north corridor (1.2 m), into the open-plan office (1.1 m) and into the meeting
room (1.0 m). Only the standard library: runs under any python3. Deterministic: the committed
files are this script's output (test_office_map checks it).
"""
import os
import sys

RESOLUTION = 0.05  # [m per pixel]
SIZE_M = 50.0
N = int(round(SIZE_M / RESOLUTION))  # pixels per side

FREE, WALL, UNKNOWN = 254, 0, 205
WALL_T = 0.15  # interior wall thickness [m]

# image[row][col], row 0 at the top (y = 50 m)
image = [[UNKNOWN] * N for _ in range(N)]


def px(v):
    return int(round(v / RESOLUTION))


def fill(x0, y0, x1, y1, value):
    """Fills the rectangle [x0, x1] x [y0, y1] (metres, y up)."""
    c0, c1 = max(0, px(x0)), min(N, px(x1))
    r0, r1 = max(0, px(y0)), min(N, px(y1))
    for r in range(r0, r1):
        row = image[N - 1 - r]
        for c in range(c0, c1):
            row[c] = value


def hwall(x0, x1, y, doors=(), t=WALL_T, dotted=None):
    """A horizontal wall from x0 to x1 centred on y, with door gaps (x_from, x_to)."""
    fill(x0, y - t / 2, x1, y + t / 2, WALL)
    for a, b in doors:
        fill(a, y - t / 2, b, y + t / 2, FREE)
    if dotted:
        a, b = dotted
        for c in range(px(a), px(b), 3):  # every third pixel column uncertain
            for r in range(px(y - t / 2), px(y + t / 2)):
                image[N - 1 - r][c] = UNKNOWN


def vwall(x, y0, y1, doors=(), t=WALL_T):
    """A vertical wall from y0 to y1 centred on x, with door gaps (y_from, y_to)."""
    fill(x - t / 2, y0, x + t / 2, y1, WALL)
    for a, b in doors:
        fill(x - t / 2, a, x + t / 2, b, FREE)


def box(cx, cy, sx, sy, value=WALL):
    fill(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2, value)


# The building: free inside the outer walls, unknown outside.
fill(1.0, 1.0, 49.0, 49.0, FREE)
hwall(1.0, 49.0, 1.1, t=0.2, dotted=(30.0, 34.0))
hwall(1.0, 49.0, 48.9, t=0.2)
vwall(1.1, 1.0, 49.0, t=0.2)
vwall(48.9, 1.0, 49.0, t=0.2)

# Main east-west corridor, 2.0 m free between y = 23.0 and 25.0.
hwall(1.0, 49.0, 23.0 - WALL_T / 2,
      doors=[(11.4, 12.6),   # D1, 1.2 m: the route leaves its start room here
             (24.0, 25.5),   # the south corridor
             (5.0, 5.9), (18.0, 18.9), (30.0, 30.9), (40.0, 41.0)])
hwall(1.0, 49.0, 25.0 + WALL_T / 2,
      doors=[(12.0, 14.5),   # the north corridor
             (6.0, 6.9), (30.0, 31.2), (44.0, 44.9)])

# South wing: a 1.5 m corridor north-south (x 24.0 .. 25.5), rooms either side.
vwall(24.0 - WALL_T / 2, 1.0, 22.85, doors=[(17.0, 17.9), (10.0, 11.0), (4.0, 4.9)])
vwall(25.5 + WALL_T / 2, 1.0, 22.85, doors=[(18.0, 19.0), (11.0, 11.9), (5.0, 6.2)])
# West rooms: 3 x 3 of about 7.5 m, internal doors of 0.9-1.0 m.
for x in (8.0, 16.0):
    vwall(x, 1.0, 22.85, doors=[(19.0, 19.9), (12.0, 13.0), (4.5, 5.4)])
for y in (8.0, 15.5):
    hwall(1.0, 23.9, y, doors=[(4.0, 4.9), (11.0, 12.0), (19.5, 20.4)])
# East rooms: two rows of larger rooms.
vwall(37.0, 1.0, 22.85, doors=[(16.0, 16.9), (6.0, 7.0)])
hwall(25.6, 48.8, 12.0, doors=[(30.0, 30.9), (42.0, 43.2)])
# Furniture in the south rooms: desks against walls, cabinets, a table.
for cx, cy in [(4.5, 21.6), (19.5, 21.6), (4.5, 12.0), (12.0, 10.5), (20.0, 4.0), (4.0, 3.2)]:
    box(cx, cy, 1.6, 0.8)
for cx, cy in [(9.0, 21.9), (15.2, 16.2), (2.0, 9.0), (22.9, 14.5)]:
    box(cx, cy, 1.2, 0.45)  # cabinets
box(31.0, 17.0, 3.0, 1.2)   # a table in the east room
box(43.0, 6.0, 2.4, 1.2)
box(14.2, 17.0, 0.5, 0.5)  # a bin in the start room's corner

# North wing: a 2.5 m corridor (x 12.0 .. 14.5) up to y = 48.8, a fire door across it at y = 32.
vwall(12.0 - WALL_T / 2, 25.15, 48.8, doors=[(28.0, 28.9), (36.0, 37.0), (44.0, 44.9)])
vwall(14.5 + WALL_T / 2, 25.15, 48.8, doors=[(39.45, 40.55),   # D3, 1.1 m into the office
                                              (29.0, 29.9), (46.0, 46.9)])
hwall(12.0, 14.5, 32.0, doors=[(12.65, 13.85)])  # D2, 1.2 m fire door (its frame 0.65 m)
# West of it: small offices.
for y in (31.0, 37.0, 43.0):
    hwall(1.0, 11.9, y, doors=[(6.0, 6.9)])
for cx, cy in [(3.0, 27.0), (3.0, 34.0), (3.0, 40.0), (3.0, 46.0)]:
    box(cx, cy, 1.6, 0.8)
box(9.0, 45.0, 1.5, 1.5, UNKNOWN)  # a dark corner SLAM never saw
# East of it: the open-plan office (x 14.65 .. 48.8, y 25.15 .. 48.8) and the meeting room.
vwall(34.0, 36.0, 44.0, doors=[(39.5, 40.5)])  # D4, 1.0 m into the meeting room
hwall(34.0, 42.0, 36.0)
hwall(34.0, 42.0, 44.0)
vwall(42.0, 36.0, 44.0)
box(38.5, 40.0, 2.4, 1.2)  # the meeting table
# Desk islands in rows, a 2.4 m aisle along y = 40 (the route), 1.6 m aisles between rows.
for row_y in (28.0, 31.2, 34.4, 45.4):
    for col_x in (17.5, 21.5, 25.5, 29.5):
        box(col_x, row_y, 3.2, 1.6)
        box(col_x, row_y, 2.4, 0.8, UNKNOWN)  # under the desks: unseen
for col_x in (17.5, 21.5, 25.5, 29.5):
    box(col_x, 37.4, 3.2, 0.8)  # single desks south of the aisle
    box(col_x, 42.6, 3.2, 0.8)  # and north of it
for cx in (44.0, 46.5):
    box(cx, 30.0, 0.8, 6.0)  # shelving
box(45.5, 42.0, 1.0, 1.0)  # a pillar


def write(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "office_floor.pgm"), "wb") as f:
        f.write(b"P5\n# iwander_cbmpc office floor, scripts/make_office_map.py\n%d %d\n255\n"
                % (N, N))
        for row in image:
            f.write(bytes(row))
    with open(os.path.join(out_dir, "office_floor.yaml"), "w") as f:
        f.write("# map_server map written by scripts/make_office_map.py\n"
                "image: office_floor.pgm\n"
                "resolution: %.2f\n"
                "origin: [0.0, 0.0, 0.0]\n"
                "negate: 0\n"
                "occupied_thresh: 0.65\n"
                "free_thresh: 0.196\n" % RESOLUTION)


if __name__ == "__main__":
    write(sys.argv[1] if len(sys.argv) > 1 else
          os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config", "worlds"))
