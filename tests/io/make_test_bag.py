#!/usr/bin/env python3
"""Writes a small ROS1 bag with python3-rosbag (an independent writer) for test_io_rosbag.

usage: make_test_bag.py OUT.bag VELODYNE_PCAP

Contents (values are a function of their indices so the C++ test can check them exactly):
  Stamps: thermal k at T0 + 0.1 k s, mono8 k at T0 + 0.05 + 0.1 k, clouds k at T0 + 0.02 + 0.1 k (T0 = 1700000000 s)
  /thermal/image_raw   sensor_msgs/Image: frames 0,1 mono16 little-endian, frame 2 16UC1 big-endian,
                       W x H = 7 x 5, value(k, x, y) = 1000 + 1000 k + 17 x + 301 y (+ 60000 at (0,0) of frame 1)
  /aux/mono8           sensor_msgs/Image mono8, 2 frames 4 x 3, value = 10 k + x + 4 y
  /velodyne_points     sensor_msgs/PointCloud2, 2 clouds of 4 points, fields x y z intensity (float32),
                       ring (uint16), time (float32, s after the header stamp); point 3 of cloud 1 is NaN
  /velodyne_packets    velodyne_msgs/VelodyneScan, the first 120 data packets of VELODYNE_PCAP in 3 messages
                       of 40, each packet stamped with its pcap capture time; then one message holding an
                       all-zero packet and one whose packet count overstates its bytes
"""
import io
import struct
import sys

import genpy
import genpy.dynamic
import rosbag
import rospy
from sensor_msgs.msg import Image, PointCloud2, PointField

HEADER_DEF = """uint32 seq
time stamp
string frame_id
"""

VELODYNE_SCAN_DEF = """Header header
VelodynePacket[] packets

================================================================================
MSG: std_msgs/Header
""" + HEADER_DEF + """
================================================================================
MSG: velodyne_msgs/VelodynePacket
time stamp
uint8[1206] data
"""

T0_S = 1700000000  # stamps are built from integers so the C++ side can expect exact nanoseconds
W, H = 7, 5


def thermal_value(k, x, y):
    v = 1000 + 1000 * k + 17 * x + 301 * y
    if k == 1 and x == 0 and y == 0:
        v += 60000
    return v


def read_pcap_udp(path, port, limit):
    """(stamp_sec, stamp_nsec, payload) of UDP packets to `port` from an Ethernet pcap."""
    out = []
    with open(path, "rb") as f:
        gh = f.read(24)
        magic = struct.unpack("<I", gh[:4])[0]
        endian = "<" if magic in (0xA1B2C3D4, 0xA1B23C4D) else ">"
        nano = magic in (0xA1B23C4D, 0x4D3CB2A1)
        linktype = struct.unpack(endian + "I", gh[20:24])[0]
        while len(out) < limit:
            rh = f.read(16)
            if len(rh) < 16:
                break
            sec, frac, incl, _orig = struct.unpack(endian + "IIII", rh)
            data = f.read(incl)
            off = 14 if linktype == 1 else 16
            if len(data) < off + 28 or data[off] >> 4 != 4:
                continue
            ihl = (data[off] & 15) * 4
            if data[off + 9] != 17:
                continue
            udp = off + ihl
            dport = struct.unpack(">H", data[udp + 2:udp + 4])[0]
            payload = data[udp + 8:]
            if dport == port and len(payload) == 1206:
                out.append((sec, frac if nano else frac * 1000, payload))
    return out


def main():
    out_path, pcap_path = sys.argv[1], sys.argv[2]
    msgs = genpy.dynamic.generate_dynamic("velodyne_msgs/VelodyneScan", VELODYNE_SCAN_DEF)
    VelodyneScan = msgs["velodyne_msgs/VelodyneScan"]
    VelodynePacket = msgs["velodyne_msgs/VelodynePacket"]

    with rosbag.Bag(out_path, "w") as bag:
        for k in range(3):
            img = Image()
            img.header.seq = k
            img.header.stamp = rospy.Time(T0_S, 100000000 * k)
            img.header.frame_id = "thermal"
            img.width, img.height = W, H
            big = k == 2
            img.encoding = "16UC1" if big else "mono16"
            img.is_bigendian = 1 if big else 0
            img.step = W * 2 + 2  # row padding: the reader must honour step
            fmt = ">H" if big else "<H"
            rows = []
            for y in range(H):
                row = b"".join(struct.pack(fmt, thermal_value(k, x, y)) for x in range(W))
                rows.append(row + b"\xAB\xCD")
            img.data = b"".join(rows)
            bag.write("/thermal/image_raw", img, img.header.stamp)

        for k in range(2):
            img = Image()
            img.header.stamp = rospy.Time(T0_S, 50000000 + 100000000 * k)
            img.width, img.height = 4, 3
            img.encoding = "mono8"
            img.step = 4
            img.data = bytes(10 * k + x + 4 * y for y in range(3) for x in range(4))
            bag.write("/aux/mono8", img, img.header.stamp)

        for k in range(2):
            pc = PointCloud2()
            pc.header.stamp = rospy.Time(T0_S, 20000000 + 100000000 * k)
            pc.header.frame_id = "velodyne"
            pc.height, pc.width = 1, 4
            pc.fields = [
                PointField("x", 0, PointField.FLOAT32, 1),
                PointField("y", 4, PointField.FLOAT32, 1),
                PointField("z", 8, PointField.FLOAT32, 1),
                PointField("intensity", 12, PointField.FLOAT32, 1),
                PointField("ring", 16, PointField.UINT16, 1),
                PointField("time", 18, PointField.FLOAT32, 1),
            ]
            pc.point_step = 22
            pc.row_step = 22 * 4
            pc.is_bigendian = False
            pc.is_dense = False
            data = b""
            for i in range(4):
                x, y, z = 1.0 + i + k, -0.5 * i, 0.25 * i
                if k == 1 and i == 3:
                    x = float("nan")
                data += struct.pack("<ffffHf", x, y, z, 10.0 * i + k, i, 0.001 * i)
            pc.data = data
            bag.write("/velodyne_points", pc, pc.header.stamp)

        packets = read_pcap_udp(pcap_path, 2368, 120)
        if len(packets) < 120:
            raise SystemExit("%s: only %d data packets" % (pcap_path, len(packets)))
        for m in range(3):
            scan = VelodyneScan()
            chunk = packets[40 * m:40 * (m + 1)]
            scan.header.seq = m
            scan.header.stamp = rospy.Time(chunk[-1][0], chunk[-1][1])
            scan.header.frame_id = "velodyne"
            for sec, nsec, payload in chunk:
                p = VelodynePacket()
                p.stamp = rospy.Time(sec, nsec)
                p.data = payload
                scan.packets.append(p)
            bag.write("/velodyne_packets", scan, scan.header.stamp)

        # Two bad messages after the good ones, written raw: a scan whose only packet is all zeros (no block
        # flags: the decoder rejects it, the reader counts it malformed), and a scan whose packet count
        # promises more bytes than it carries (the reader skips the message).
        last = rospy.Time(packets[119][0], packets[119][1])
        bad = VelodyneScan()
        bad.header.stamp = last + rospy.Duration(0, 1000000)
        p = VelodynePacket()
        p.stamp = bad.header.stamp
        p.data = bytes(1206)
        bad.packets.append(p)
        buf = io.BytesIO()
        bad.serialize(buf)
        raw = buf.getvalue()
        bag.write("/velodyne_packets", ("velodyne_msgs/VelodyneScan", raw, VelodyneScan._md5sum, VelodyneScan),
                  bad.header.stamp, raw=True)
        bad.header.stamp = last + rospy.Duration(0, 2000000)
        buf = io.BytesIO()
        bad.serialize(buf)
        raw = bytearray(buf.getvalue())
        count_at = 4 + 8 + 4 + len(bad.header.frame_id)
        raw[count_at:count_at + 4] = struct.pack("<I", 2)
        bag.write("/velodyne_packets", ("velodyne_msgs/VelodyneScan", bytes(raw), VelodyneScan._md5sum, VelodyneScan),
                  bad.header.stamp, raw=True)


if __name__ == "__main__":
    main()
