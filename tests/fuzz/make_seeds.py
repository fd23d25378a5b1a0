#!/usr/bin/env python3
"""Writes the small hand-made seed inputs committed under tests/fuzz/seeds/<harness>/.

Run once from the repository root (python3 tests/fuzz/make_seeds.py [DATA_DIR]); the output is
committed, so CI does not need Python. Real data comes from DATA_DIR (default ../shared/data):
image crops of the EuRoC excerpt, its sensor.yaml. The larger seeds (g2o graphs, YAML files) are
copied and cut at configure time by tests/fuzz/CMakeLists.txt instead.
"""
import os
import struct
import sys
import zlib

ROOT = os.path.dirname(os.path.abspath(__file__))
DATA = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "..", "..", "..", "shared", "data")
SEEDS = os.path.join(ROOT, "seeds")


def write(harness, name, content):
    folder = os.path.join(SEEDS, harness)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(content)


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields, at = [], 0
    while len(fields) < 4:
        while data[at:at + 1].isspace():
            at += 1
        if data[at:at + 1] == b"#":
            at = data.index(b"\n", at)
            continue
        start = at
        while not data[at:at + 1].isspace():
            at += 1
        fields.append(data[start:at])
    width, height = int(fields[1]), int(fields[2])
    pixels = data[at + 1:at + 1 + width * height]
    return width, height, pixels


def crop(image, x, y, w, h):
    width, _, pixels = image
    return b"".join(pixels[(y + r) * width + x:(y + r) * width + x + w] for r in range(h))


def pgm(w, h, pixels, maxval=255, comment=b""):
    return b"P5\n" + comment + b"%d %d\n%d\n" % (w, h, maxval) + pixels


left = read_pgm(os.path.join(DATA, "images/euroc_loop_pairs/left_img_0.pgm"))
right = read_pgm(os.path.join(DATA, "images/euroc_loop_pairs/right_img_0.pgm"))
left_crop = crop(left, 300, 200, 16, 8)
right_crop = crop(right, 300, 200, 16, 8)

# ---- pgm ---------------------------------------------------------------------------------------
write("pgm", "euroc_crop_16x8.pgm", pgm(16, 8, left_crop))
write("pgm", "comment_4x2.pgm", pgm(4, 2, left_crop[:8], comment=b"# a comment\n"))
sixteen = b"".join(struct.pack(">H", v * 257) for v in left_crop[:8])
write("pgm", "sixteen_bit_4x2.pgm", pgm(4, 2, sixteen, maxval=65535))
write("pgm", "huge_header.pgm", b"P5 65535 65535 255\n" + left_crop)

# ---- stereo decoder: width, height, modes, frame modes, size modes, stride mode, pixels --------
interleaved = bytes(b for pair in zip(left_crop, right_crop) for b in pair)
write("stereo_decoder", "interleaved_16x8_grey", bytes([15, 7, 0, 0, 0, 0]) + interleaved)
write("stereo_decoder", "interleaved_16x8_rggb", bytes([15, 7, 2, 0, 0, 0]) + interleaved)
write("stereo_decoder", "planar_16x8_bggr", bytes([15, 7, 8, 1, 0, 0]) + left_crop + right_crop)
write("stereo_decoder", "short_frame", bytes([15, 7, 0, 0, 0, 3]) + interleaved[:100])

# ---- vocabulary: mode byte (bit 0: repair the header), then the file ---------------------------
def vocabulary(branching, depth):
    nodes = [(0, 0, 0xFFFFFFFF)]  # (first child, children, word) breadth first
    level, words = [0], 0
    for _ in range(depth):
        next_level = []
        for parent in level:
            first = len(nodes)
            nodes[parent] = (first, branching, 0xFFFFFFFF)
            for _ in range(branching):
                next_level.append(len(nodes))
                nodes.append((0, 0, 0xFFFFFFFF))
        level = next_level
    for index in level:
        nodes[index] = (0, 0, words)
        words += 1
    payload = b""
    for i, (first, children, word) in enumerate(nodes):
        centroid = bytes((i * 37 + k * 11) & 0xFF for k in range(32))
        payload += centroid + struct.pack("<III", first, children, word)
    payload += b"".join(struct.pack("<f", 0.5 + w / 10.0) for w in range(words))
    header = b"LCVVOCAB" + struct.pack("<IIIIII", 1, 256, branching, depth, len(nodes), words)
    header += struct.pack("<Q", len(payload)) + struct.pack("<I", zlib.crc32(payload))
    header += struct.pack("<I", zlib.crc32(header))
    return header + payload


write("vocabulary", "k2_l2_exact", b"\x00" + vocabulary(2, 2))
write("vocabulary", "k2_l2_repair", b"\x01" + vocabulary(2, 2))
write("vocabulary", "k3_l2_repair", b"\x01" + vocabulary(3, 2))
broken = bytearray(vocabulary(2, 2))
broken[48 + 44 + 32] = 5  # node 1's first child: the repair mode reaches validate_structure()
write("vocabulary", "k2_l2_bad_tree_repair", b"\x01" + bytes(broken))

# ---- replay layouts: entries (name byte, u16 length, content) ----------------------------------
NAMES = ["times.txt", "calib.txt", "poses.txt", "image_0/000000.pgm", "image_1/000000.pgm",
         "image_0/000001.pgm", "image_1/000001.pgm", "cam0/data.csv", "cam1/data.csv",
         "cam0/sensor.yaml", "cam1/sensor.yaml", "cam0/data/a.pgm", "cam1/data/a.pgm",
         "cam0/data/b.pgm", "cam1/data/b.pgm", "mav0/cam0/data.csv", "mav0/cam1/data.csv",
         "mav0/cam0/data/a.pgm", "mav0/cam1/data/a.pgm",
         "mav0/state_groundtruth_estimate0/data.csv", "raw_frames.yaml", "000000.raw",
         "000001.raw"]


def entry(name, content):
    return bytes([NAMES.index(name)]) + struct.pack("<H", len(content)) + content


def numbered(template, number, content):
    return bytes([0x80 | template]) + number.to_bytes(5, "little") + struct.pack(
        "<H", len(content)) + content


small_left = pgm(16, 8, left_crop)
small_right = pgm(16, 8, right_crop)
p0 = b"P0: 458.6 0 8 0 0 457.3 4 0 0 0 1 0\n"
p1 = b"P1: 458.6 0 8 -50.2 0 457.3 4 0 0 0 1 0\n"
pose = b"1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1 0.5\n"
write("replay_layouts", "kitti_two_frames",
      entry("times.txt", b"0.0\n0.1\n") + entry("calib.txt", p0 + p1) + entry("poses.txt", pose) +
      entry("image_0/000000.pgm", small_left) + entry("image_1/000000.pgm", small_right) +
      entry("image_0/000001.pgm", small_right) + entry("image_1/000001.pgm", small_left))
write("replay_layouts", "kitti_no_times_numbered",
      entry("calib.txt", p0 + p1) + entry("image_0/000000.pgm", small_left) +
      entry("image_1/000000.pgm", small_right) + numbered(0, 2, small_left) +
      numbered(1, 2, small_right))
with open(os.path.join(DATA, "images/euroc_micro/cam0/sensor.yaml"), "rb") as f:
    sensor0 = f.read()
with open(os.path.join(DATA, "images/euroc_micro/cam1/sensor.yaml"), "rb") as f:
    sensor1 = f.read()
csv = b"#timestamp [ns],filename\n1403715273262142976,a.png\n1403715273312143104,b.pgm\n"
write("replay_layouts", "euroc_flat",
      entry("cam0/data.csv", csv) + entry("cam1/data.csv", csv) +
      entry("cam0/sensor.yaml", sensor0) + entry("cam1/sensor.yaml", sensor1) +
      entry("cam0/data/a.pgm", small_left) + entry("cam1/data/a.pgm", small_right) +
      entry("cam0/data/b.pgm", small_left) + entry("cam1/data/b.pgm", small_right))
truth = (b"#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n"
         b"1403715273262142976,1,2,3,1,0,0,0\n1403715273312143104,1.1,2,3,1,0,0,0\n")
write("replay_layouts", "euroc_mav0",
      entry("mav0/cam0/data.csv", csv[:-16]) + entry("mav0/cam1/data.csv", csv[:-16]) +
      entry("mav0/cam0/data/a.pgm", small_left) + entry("mav0/cam1/data/a.pgm", small_right) +
      entry("mav0/state_groundtruth_estimate0/data.csv", truth))
raw_info = (b"%YAML:1.0\n---\nwidth: 16\nheight: 8\nformat: \"stereo-interleaved-16\"\n"
            b"frame_rate_hz: 10.\n")
write("replay_layouts", "raw_interleaved",
      entry("raw_frames.yaml", raw_info) + entry("times.txt", b"0.0\n0.1\n") +
      entry("000000.raw", interleaved) + entry("000001.raw", interleaved[:64]))

# ---- calibration: lcv's stereo layout -----------------------------------------------------------
camera = (b"  resolution: [752, 480]\n  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
          b"  distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n")
write("calibration", "stereo_layout.yaml",
      b"%YAML:1.0\n---\nleft:\n" + camera + b"right:\n" + camera +
      b"rotation_right_from_left: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      b"translation_right_from_left: [-0.11, 0, 0]\n")

# ---- config: a few keys of each kind ----------------------------------------------------------
write("config", "small.yaml",
      b"%YAML:1.0\n---\ncamera:\n  width: 640\n  height: 480\n  focal: 500.0\n"
      b"decoder:\n  bayer: rggb\nguided_sampling:\n  pairs_per_frame: 5\n"
      b"map:\n  max_loops: 1000\n")
write("config", "flow.yaml", b"%YAML:1.0\n---\ncamera: {width: 320, height: 240}\n")
write("config", "angle_bins.yaml", b"%YAML:1.0\n---\nfeatures:\n  angle_bins: 360\n")
write("config", "loop_budget.yaml",
      b"%YAML:1.0\n---\nmap:\n  max_loops: 100\n  loop_burst: 60\n  max_loops_per_window: 3\n")
write("config", "odometry.yaml",
      b"%YAML:1.0\n---\nodometry:\n  subpixel_radius: 8\n  subpixel_search: 4\n"
      b"  min_disparity_px: 0.05\n  max_translation_m: 2.0\n  subpixel_fit: equiangular\n")
write("config", "loop_sigma.yaml",
      b"%YAML:1.0\n---\nmap:\n  metric_loop_sigma_m: 0.1\n  metric_loop_sigma_m_per_m: 2.0\n"
      b"  metric_loop_sigma_rad: 0.03\n")

# ---- writers: strings separated by 0xFF ---------------------------------------------------------
write("writers", "plain", b"euroc_micro\xffreplay:/data/a,b\xffquote \" and \\ backslash")
write("writers", "controls", b"tab\there\nnew line\xff\x01\x1f\x7f\xff")
write("writers", "utf8", "caf\u00e9 \u2713 \U0001f600".encode() + b"\xff\xc3\x28 \xed\xa0\x80 \xf4\x90")
write("writers", "numbers", struct.pack("<dddd", float("inf"), float("nan"), -0.0, 5e-324))
