# pinhole intrinsics [px]; depth_scale = depth units per metre
fx: 157.5
fy: 157.5
cx: 95.5
cy: 71.5
width: 192
height: 144
depth_scale: 5000
