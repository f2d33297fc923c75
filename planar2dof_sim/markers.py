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
Live visualisation of the arm: a MarkerArray of the model's outputs, frame ``world``.

Each link is a cylinder at its centre-of-mass pose (the cylinder's axis is marker z, the
link's axis is body x, hence the quarter turn about y), each joint a sphere at the parent's
attachment point, and the end effector leaves a trail of its recent positions.
"""

from collections import deque
import math

from geometry_msgs.msg import Point, Pose, Quaternion
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .model import quaternion

#: Rotation taking the marker's z axis onto the link's x axis (a quarter turn about y).
CYLINDER_TO_LINK = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)
LINK_COLOURS = (ColorRGBA(r=0.2, g=0.4, b=0.8, a=1.0), ColorRGBA(r=0.9, g=0.5, b=0.1, a=1.0),
                ColorRGBA(r=0.3, g=0.7, b=0.3, a=1.0))
JOINT_COLOUR = ColorRGBA(r=0.2, g=0.2, b=0.2, a=1.0)
TRAIL_COLOUR = ColorRGBA(r=0.8, g=0.1, b=0.1, a=1.0)
JOINT_SPHERE_DIAMETER = 0.015  # [m], a little wider than link 2
TRAIL_WIDTH = 0.002  # [m]


def _point(p):
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


class ArmMarkers:
    """
    Build the MarkerArray of the arm from the chain's outputs.

    :param chain: :class:`~planar2dof_sim.model.chain.SerialChain` (link sizes)
    :param trail_length: number of end-effector positions kept in the trail
    """

    def __init__(self, chain, trail_length=200):
        self.chain = chain
        self.trail = deque(maxlen=trail_length)

    def joint_positions(self, outputs):
        """
        Return the attachment point of every joint on its parent, world frame [m].

        Joint 1 sits at the base; joint i + 1 at link i's distal end, from its CM pose.
        """
        points = [[0.0, 0.0, 0.0]]
        for link, centre, q in zip(self.chain.links[:-1], outputs.cm_positions,
                                   outputs.link_orientations):
            points.append(centre + quaternion.to_matrix(q) @ link.distal.offset_b)
        return points

    def note(self, outputs):
        """Add the end effector of one instant to the trail, building nothing."""
        self.trail.append(_point(outputs.end_effector))

    def build(self, outputs, stamp):
        """
        Return the MarkerArray for one instant (its end effector joins the trail).

        :param outputs: :class:`~planar2dof_sim.model.chain.ChainOutputs`
        :param stamp: builtin_interfaces/Time of the markers
        """
        self.note(outputs)
        markers = []
        for i, (link, centre, q) in enumerate(zip(self.chain.links, outputs.cm_positions,
                                                  outputs.link_orientations)):
            orientation = quaternion.multiply(q, CYLINDER_TO_LINK)
            markers.append(self._marker('links', i, Marker.CYLINDER, stamp, Pose(
                position=_point(centre),
                orientation=Quaternion(w=orientation[0], x=orientation[1],
                                       y=orientation[2], z=orientation[3])),
                (2 * link.radius, 2 * link.radius, link.length),
                LINK_COLOURS[i % len(LINK_COLOURS)]))
        for i, position in enumerate(self.joint_positions(outputs)):
            markers.append(self._marker('joints', i, Marker.SPHERE, stamp,
                                        Pose(position=_point(position)),
                                        (JOINT_SPHERE_DIAMETER,) * 3, JOINT_COLOUR))
        trail = self._marker('end_effector_trail', 0, Marker.LINE_STRIP, stamp, Pose(),
                             (TRAIL_WIDTH, 0.0, 0.0), TRAIL_COLOUR)
        trail.points = list(self.trail)
        markers.append(trail)
        return MarkerArray(markers=markers)

    @staticmethod
    def _marker(namespace, marker_id, kind, stamp, pose, scale, colour):
        marker = Marker(ns=namespace, id=marker_id, type=kind, action=Marker.ADD, pose=pose,
                        color=colour)
        marker.header.stamp, marker.header.frame_id = stamp, 'world'
        marker.scale.x, marker.scale.y, marker.scale.z = scale
        return marker
