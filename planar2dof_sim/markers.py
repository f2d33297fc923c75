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

Each link is drawn from the visuals of its URDF (:class:`~planar2dof_sim.description.arm.Visual`:
cylinders, boxes, spheres; a mesh as the body's inertia-equivalent box), placed by the link
frame's pose, which the model gives as the centre-of-mass pose and the proximal port's
offset (the link frame's origin, body axes). Each joint is a sphere at its parent's
attachment point, and the end effector leaves a trail of its recent positions.
"""

from collections import deque

from geometry_msgs.msg import Point, Pose, Quaternion
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .model import quaternion

LINK_COLOURS = (ColorRGBA(r=0.2, g=0.4, b=0.8, a=1.0), ColorRGBA(r=0.9, g=0.5, b=0.1, a=1.0),
                ColorRGBA(r=0.3, g=0.7, b=0.3, a=1.0))
JOINT_COLOUR = ColorRGBA(r=0.2, g=0.2, b=0.2, a=1.0)
TRAIL_COLOUR = ColorRGBA(r=0.8, g=0.1, b=0.1, a=1.0)
JOINT_SPHERE_DIAMETER = 0.015  # [m], a little wider than link 2
TRAIL_WIDTH = 0.002  # [m]
#: Marker type and scale (x, y, z) [m] of each visual shape from its size.
SHAPES = {
    'cylinder': (Marker.CYLINDER, lambda size: (2 * size[0], 2 * size[0], size[1])),
    'box': (Marker.CUBE, lambda size: tuple(size)),
    'sphere': (Marker.SPHERE, lambda size: (2 * size[0],) * 3),
}


def _point(p):
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


class ArmMarkers:
    """
    Build the MarkerArray of the arm from the chain's outputs.

    :param chain: :class:`~planar2dof_sim.model.chain.SerialChain` (its ports)
    :param visuals: per link, base first, the visuals of its URDF body (link frame)
    :param trail_length: number of end-effector positions kept in the trail
    """

    def __init__(self, chain, visuals, trail_length=200):
        self.chain = chain
        self.visuals = [tuple(link_visuals) for link_visuals in visuals]
        if len(self.visuals) != chain.n_links:
            raise ValueError(f'{len(self.visuals)} lists of visuals for {chain.n_links} links')
        # Each visual's pose in its body frame: the link frame's origin, then the visual's.
        self._in_body = [[(link.proximal.offset_b + visual.position,
                           quaternion.from_matrix(visual.rotation)) for visual in link_visuals]
                         for link, link_visuals in zip(chain.links, self.visuals)]
        self.trail = deque(maxlen=trail_length)

    def joint_positions(self, outputs):
        """
        Return the attachment point of every joint on its parent, world frame [m].

        Joint 1 sits at the ground's port; joint i + 1 at link i's distal port, from its CM
        pose.
        """
        points = [self.chain.ground.distal.offset_b]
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
        for i, (placed, link_visuals, centre, q) in enumerate(zip(
                self._in_body, self.visuals, outputs.cm_positions, outputs.link_orientations)):
            rotation = quaternion.to_matrix(q)
            for (offset_b, q_visual), visual in zip(placed, link_visuals):
                kind, scale = SHAPES[visual.shape]
                orientation = quaternion.multiply(q, q_visual)
                colour = (ColorRGBA(r=visual.rgba[0], g=visual.rgba[1], b=visual.rgba[2],
                                    a=visual.rgba[3]) if visual.rgba is not None
                          else LINK_COLOURS[i % len(LINK_COLOURS)])
                markers.append(self._marker('links', len(markers),
                                            kind, stamp, Pose(
                    position=_point(centre + rotation @ offset_b),
                    orientation=Quaternion(w=orientation[0], x=orientation[1],
                                           y=orientation[2], z=orientation[3])),
                    scale(visual.size), colour))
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
        marker.scale.x, marker.scale.y, marker.scale.z = (float(v) for v in scale)
        return marker
