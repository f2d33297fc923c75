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


"""The names of the paper's arm's links and joints (no numba, so light to import)."""


def numbered_names(kind, count):
    """
    Return the paper's arm's link or joint names, numbered from 1: link1 … linkN.

    The one spelling of them (link1, joint2, …) for the chain, its URDF, the topics and the
    controllers; a URDF arm keeps its own names.

    :param kind: ``'link'`` or ``'joint'``
    :param count: N
    """
    return [f'{kind}{i + 1}' for i in range(count)]
