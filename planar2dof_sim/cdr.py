# Copyright 2026 The planar2dof_sim Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Fixed-layout CDR encoders for the messages the plant publishes every step (no rclpy).

rclpy converts a message object into C and serializes it on every publish; for the small,
fixed-shape messages of a control step that conversion costs several times what sending
the bytes does. A message whose strings and sequence lengths stay the same for a whole run
(the joint names, the frame ids, the number of links) has a fixed CDR layout: an
:class:`Encoder` computes it once, as a :class:`struct.Struct`, and packs each step's
numbers into it. ``Publisher.publish`` takes the bytes as they are.

The encoding is plain CDR (XCDR1, little endian: the encapsulation header ``00 01 00 00``),
each primitive aligned to its size from the start of the payload, strings as a uint32
length that counts the terminating NUL, sequences as a uint32 count before the elements;
padding bytes are zero (rclpy leaves them uninitialised).
"""

import struct

#: CDR encapsulation header: plain CDR, little endian.
ENCAPSULATION = b'\x00\x01\x00\x00'

_SIZES = {'i': 4, 'I': 4, 'd': 8}


class Encoder:
    """
    One message layout: constant strings and counts baked in, numbers packed per message.

    Build it field by field in message order (:meth:`int32`, :meth:`uint32`,
    :meth:`float64`, :meth:`string`, :meth:`constant`, :meth:`header`), then :meth:`build`
    it and :meth:`pack` the numbers in the same order.
    """

    def __init__(self):
        self._format = ['<']
        self._offset = 0  # payload bytes laid out so far (after the encapsulation header)
        self._constants = []  # (index among the packed values, value)
        self._values = 0  # values in the struct, constants included

    def _align(self, size):
        pad = -self._offset % size
        if pad:
            self._format.append(f'{pad}x')
            self._offset += pad

    def _field(self, code, count=1):
        if count == 0:  # an empty sequence's elements: nothing to align or pack
            return self
        self._align(_SIZES[code])
        self._format.append(f'{count}{code}' if count > 1 else code)
        self._offset += _SIZES[code] * count
        self._values += count
        return self

    def int32(self, count=1):
        """Lay out ``count`` int32 numbers packed per message."""
        return self._field('i', count)

    def uint32(self, count=1):
        """Lay out ``count`` uint32 numbers packed per message."""
        return self._field('I', count)

    def float64(self, count=1):
        """Lay out ``count`` float64 numbers packed per message."""
        return self._field('d', count)

    def constant(self, value):
        """Lay out a constant uint32 (a sequence's count, a fixed size or stride)."""
        self._constants.append((self._values, value))
        return self._field('I')

    def string(self, text):
        """Lay out a constant text: UTF-8, NUL-terminated, a uint32 length counting the NUL."""
        data = text.encode('utf-8') + b'\x00'
        self.constant(len(data))
        self._format.append(f'{len(data)}s')
        self._constants.append((self._values, data))
        self._values += 1
        self._offset += len(data)
        return self

    def header(self, frame_id):
        """Lay out std_msgs/Header: stamp (int32 sec, uint32 nanosec), constant frame_id."""
        return self.int32().uint32().string(frame_id)

    def build(self):
        """Finish the layout; return self (packs from then on)."""
        self._struct = struct.Struct(''.join(self._format))
        slots = [None] * self._values
        for index, value in self._constants:
            slots[index] = value
        self._slots = slots
        self._free = [i for i, value in enumerate(slots) if value is None]
        return self

    @property
    def size(self):
        """Return the payload size [bytes], encapsulation header included."""
        return len(ENCAPSULATION) + self._struct.size

    def pack(self, *values):
        """Return the CDR bytes of one message from its numbers, in layout order."""
        slots = self._slots
        for index, value in zip(self._free, values):
            slots[index] = value
        return ENCAPSULATION + self._struct.pack(*slots)


def joint_state(names):
    """
    Return the encoder of sensor_msgs/JointState with ``names`` and one value each.

    Packs: stamp sec, nanosec, then positions, velocities, efforts (one per name).
    """
    encoder = Encoder().header('').constant(len(names))
    for name in names:
        encoder.string(name)
    for _ in range(3):  # position, velocity, effort
        encoder.constant(len(names)).float64(len(names))
    return encoder.build()


def clock():
    """Return the encoder of rosgraph_msgs/Clock. Packs: sec, nanosec."""
    return Encoder().int32().uint32().build()


def pose_array(n_poses, frame_id):
    """
    Return the encoder of geometry_msgs/PoseArray of ``n_poses`` poses.

    Packs: stamp sec, nanosec, then x, y, z, qx, qy, qz, qw of each pose.
    """
    return Encoder().header(frame_id).constant(n_poses).float64(7 * n_poses).build()


def point_stamped(frame_id):
    """Return the encoder of geometry_msgs/PointStamped. Packs: sec, nanosec, x, y, z."""
    return Encoder().header(frame_id).float64(3).build()


def wrench_stamped(frame_id):
    """
    Return the encoder of geometry_msgs/WrenchStamped.

    Packs: stamp sec, nanosec, force x, y, z, torque x, y, z.
    """
    return Encoder().header(frame_id).float64(6).build()


def float64_multi_array(labels, shape):
    """
    Return the encoder of a row-major std_msgs/Float64MultiArray of a fixed shape.

    :param labels: one label per dimension
    :param shape: size of each dimension
    Packs: the data, row-major.
    """
    encoder = Encoder().constant(len(shape))
    stride = 1
    strides = []
    for size in reversed(shape):
        stride *= size
        strides.append(stride)
    for label, size, dim_stride in zip(labels, shape, reversed(strides)):
        encoder.string(label).constant(size).constant(dim_stride)
    total = strides[-1] if strides else 0
    return encoder.constant(0).constant(total).float64(total).build()
