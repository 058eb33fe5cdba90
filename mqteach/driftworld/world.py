"""The pymunk space of a ContinuousWorld: static obstacles, border walls, one robot.

Obstacle rectangles become static boxes, the border four static segments; the
robot is a dynamic disc. Every new contact between the robot and a wall or an
obstacle (pymunk's ``begin`` callback) counts as one collision. pymunk's y axis is
just a coordinate here: the world's (x, y) are used unchanged (y south).
"""

from __future__ import annotations

ROBOT, WALL = 1, 2  # pymunk collision types


def _count_begin(arbiter, space, data):
    # Module-level callbacks (not lambdas), so that the space stays picklable.
    data["collisions"] += 1
    data["touching"] += 1


def _count_separate(arbiter, space, data):
    data["touching"] -= 1


class PhysicsWorld:
    """A pymunk ``Space`` holding the world's walls and the robot's body.

    Attributes:
        space: the pymunk Space (no gravity, no global damping: drag is explicit).
        body: the robot's pymunk Body; ``shape`` its Circle.
        contacts: dict with ``"collisions"``, the number of contacts begun, and
            ``"touching"``, the number of contacts going on now.
    """

    def __init__(self, world, robot, position=None):
        import pymunk

        self.world, self.robot = world, robot
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        static = space.static_body
        shapes = []
        for rect in world.obstacles:
            verts = [(rect.x0, rect.y0), (rect.x1, rect.y0), (rect.x1, rect.y1), (rect.x0, rect.y1)]
            shapes.append(pymunk.Poly(static, verts))
        w, h = world.width, world.height
        corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
        for i in range(4):
            shapes.append(pymunk.Segment(static, corners[i], corners[(i + 1) % 4], 0.0))
        for shape in shapes:
            shape.collision_type = WALL
            shape.elasticity = 0.0
            shape.friction = 0.3
        space.add(*shapes)
        body = pymunk.Body(robot.mass, pymunk.moment_for_circle(robot.mass, 0.0, robot.radius))
        body.position = world.start if position is None else tuple(position)
        shape = pymunk.Circle(body, robot.radius)
        shape.collision_type = ROBOT
        shape.elasticity = 0.0
        shape.friction = 0.3
        space.add(body, shape)
        self.contacts = {"collisions": 0, "touching": 0}
        space.on_collision(
            ROBOT, WALL, begin=_count_begin, separate=_count_separate, data=self.contacts
        )
        self.space, self.body, self.shape = space, body, shape

    @property
    def collisions(self) -> int:
        return self.contacts["collisions"]

    @property
    def touching(self) -> bool:
        return self.contacts["touching"] > 0
