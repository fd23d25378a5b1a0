# lcv::port_v4l2 — V4L2 streaming capture (mmap buffers) behind the lcv::port::Camera interface,
# with a system-call boundary (V4l2System) so tests can run it against a fake device.
# Header: port/include/lcv/port/v4l2_camera.hpp. Linux only (linux/videodev2.h).
lcv_add_port(v4l2 SOURCES v4l2_camera.cpp)
