"""
screwjet._core: the compiled extension (see the screwjet package docstring).

Conventions: screws (w, v), angular first; frames 'spatial' | 'body' | 'hybrid'.
"""
from __future__ import annotations
import enum
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ArgumentTypeError', 'CPP_VERSION', 'Chain', 'ClosureDerivatives', 'CompatibilityCondition', 'DynamicModel', 'FkDerivatives', 'Frame', 'Inertia', 'LieClosure', 'LocalMobility', 'Loop', 'MAX_ORDER', 'MassMatrixDerivatives', 'Mechanism', 'MechanismSingularities', 'MotionSpace', 'ScrewDerivatives', 'SingularityEscape', 'Tree', 'ad_matrix', 'adjoint_matrix', 'body_poses', 'classify_singularities', 'closure_derivatives', 'coriolis_matrix', 'derivative_index', 'entry_count', 'exp_screw', 'fk', 'fk_derivatives', 'fk_taylor', 'forward_dynamics', 'forward_dynamics_derivatives', 'get_memory_limit', 'gravity_torques', 'hat', 'inverse_dynamics', 'inverse_dynamics_derivatives', 'inverse_dynamics_second_derivatives', 'inverse_dynamics_time_derivatives', 'inverse_kinematics_derivatives', 'jacobian', 'jacobian_derivative', 'jacobian_time_derivatives', 'lie_bracket', 'lie_closure', 'local_mobility', 'mass_matrix', 'mass_matrix_derivatives', 'motion_space', 'point_derivatives', 'screw_derivatives', 'screw_taylor', 'se3_inverse', 'sea_motor_trajectory', 'set_memory_limit', 'singularity_escape', 'skew', 'twist_derivatives', 'vee']
class ArgumentTypeError(TypeError, ValueError):
    """
    An argument of the wrong type. A TypeError, and a ValueError too for callers that catch the ValueError earlier versions raised.
    """
class Frame(enum.Enum):
    """
    Frame a screw is written in: SPATIAL (Pinocchio WORLD), BODY (LOCAL), HYBRID (LOCAL_WORLD_ALIGNED: body origin, spatial axes).
    """
    BODY = ...
    HYBRID = ...
    SPATIAL = ...
    @classmethod
    def __new__(cls, value):
        ...
class Chain:
    """
    An immutable serial chain of one-DOF joints (MATH.md §2).
    
    Joint r (0-based) connects body r-1 (ground for r = 0) to body r. Both descriptions are kept
    and converted exactly: body-fixed C_r = C_{r-1} B_r exp(X_r q_r), and spatial (product of
    exponentials) C_r = exp(Y_0 q_0) ... exp(Y_r q_r) A_r. The tip frame sits on the last body.
    A Chain may be shared by any number of threads: each call takes its own workspace.
    
    Build one with Chain.from_spatial, Chain.from_body or Chain.from_dh.
    """
    @staticmethod
    def from_body(screws: numpy.typing.ArrayLike, offsets: numpy.typing.ArrayLike, tip: typing.Any = None, kinds: typing.Any = None) -> Chain:
        """
        Chain from the body-fixed description.
        
        Parameters
        ----------
        screws : (6, n) array
            X_r, the joint screw of joint r in body r's own frame.
        offsets : (n, 4, 4) array
            B_r, the pose of body r relative to body r-1 at q_r = 0.
        tip : (4, 4) array, optional
            The tip frame relative to the last body (identity by default).
        kinds : sequence of str, optional
            As in from_spatial.
        """
    @staticmethod
    def from_dh(table: typing.Any, convention: typing.Any = 'standard', joint_types: typing.Any = None, tip: typing.Any = None) -> Chain:
        """
        Chain from a Denavit-Hartenberg table.
        
        Parameters
        ----------
        table : (n, 4) array
            Rows (theta_offset, d, a, alpha): metres and radians.
        convention : {'standard', 'modified'}
            standard: T_r = RotZ(theta + q) TransZ(d) TransX(a) RotX(alpha);
            modified (Craig): T_r = RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d), the row holding
            a_{r-1} and alpha_{r-1}. Prismatic rows add q to d instead.
        joint_types : sequence of str, optional
            'revolute' (default) or 'prismatic' per row.
        tip : (4, 4) array, optional
            The tip frame relative to the last DH frame.
        
        Body r's frame is DH frame r.
        """
    @staticmethod
    def from_spatial(screws: numpy.typing.ArrayLike, home: numpy.typing.ArrayLike, body_poses: numpy.typing.ArrayLike | None = None, kinds: typing.Any = None) -> Chain:
        """
        Chain from the spatial (product-of-exponentials) description.
        
        Parameters
        ----------
        screws : (6, n) array
            Y_r, the joint screws (w, v) in the spatial frame at q = 0, one per column.
        home : (4, 4) array
            The tip pose at q = 0.
        body_poses : (n, 4, 4) array, optional
            A_r, the pose of body r at q = 0. By default every body frame coincides with the
            home frame at q = 0.
        kinds : sequence of str, optional
            'revolute' | 'prismatic' | 'helical' per joint, checked against the screws; inferred
            from them when omitted (unit w and zero pitch: revolute; unit w: helical; w = 0 and
            unit v: prismatic).
        
        Raises
        ------
        ValueError
            For a wrong shape, NaN/inf, a zero screw, an axis that is not of unit length (within
            1e-6; such axes are rescaled exactly), a pose that is not a rigid transformation, or
            kinds that contradict the screws.
        """
    @staticmethod
    def from_urdf(path_or_xml: typing.Any, base: typing.Any, tip: typing.Any, locked: typing.Any = None, *, max_bytes: int = 67108864) -> Chain:
        """
        ``Chain.from_urdf``: the serial chain between links ``base`` and ``tip`` of a URDF.
        
        See :func:`load_urdf` (which also returns the joint names, limits and locked values)
        for the parameters and the conventions.
        """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def body_screws(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        X_r: joint screws in their own body frames, (6, n) (a copy).
        """
    @property
    def dof(self) -> int:
        """
        Number of joints n.
        """
    @property
    def home(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tip pose at q = 0, (4, 4).
        """
    @property
    def kinds(self) -> list[str]:
        """
        Joint kinds, 'revolute' | 'prismatic' | 'helical', one per joint.
        """
    @property
    def pitches(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pitch h = w . v of each joint (0 for revolute and prismatic), (n,).
        """
    @property
    def reference_placements(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        A_r = C_r(0): pose of body r at q = 0, (n, 4, 4).
        """
    @property
    def relative_placements(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        B_r: pose of body r relative to body r-1 at q = 0, (n, 4, 4).
        """
    @property
    def spatial_screws_at_zero(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Y_r: joint screws in the spatial frame at q = 0, (6, n) (a copy).
        """
    @property
    def tip(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tip frame relative to the last body, (4, 4).
        """
class Tree:
    """
    An immutable kinematic tree of one-DOF joints on a fixed base.
    
    Joint r moves body r relative to body parents[r] (-1: the ground), with parents[r] < r: the
    joints are numbered from the root outwards and q[r] is joint r's value (tree.joint_names
    gives the order of q). Body r's pose is C_r = C_parent B_r exp(X_r q_r). Named frames (URDF
    links, tools) sit on bodies. The serial Chain is the tree whose parents are r - 1.
    
    Every kinematic function takes a Tree with a target ``body=``: a frame (link) name, a body
    index, or a list of them (one leading axis per target). A target's results are those of the
    serial chain of its path (tree.chain(target)), placed in tree joint numbers.
    
    Build one with Tree.from_spatial or Tree.from_body.
    """
    @staticmethod
    def from_body(parents: typing.Any, screws: numpy.typing.ArrayLike, offsets: numpy.typing.ArrayLike, kinds: typing.Any = None, joint_names: typing.Any = None, frames: typing.Any = None) -> Tree:
        """
        Tree from the body-fixed description.
        
        Parameters
        ----------
        parents : sequence of int
            As in from_spatial.
        screws : (6, n) array
            X_r, the joint screw of joint r in body r's own frame.
        offsets : (n, 4, 4) array
            B_r, the pose of body r in its parent body's frame (the ground's) at q_r = 0.
        kinds, joint_names, frames
            As in from_spatial.
        """
    @staticmethod
    def from_spatial(parents: typing.Any, screws: numpy.typing.ArrayLike, body_poses: numpy.typing.ArrayLike | None = None, kinds: typing.Any = None, joint_names: typing.Any = None, frames: typing.Any = None) -> Tree:
        """
        Tree from the spatial description.
        
        Parameters
        ----------
        parents : sequence of int
            parents[r] in -1..r-1: the joint whose body carries joint r (-1: the ground).
        screws : (6, n) array
            Y_r, the joint screws (w, v) in the spatial frame at q = 0.
        body_poses : (n, 4, 4) array, optional
            A_r, the pose of body r at q = 0 (identity by default).
        kinds : sequence of str, optional
            'revolute' | 'prismatic' | 'helical' per joint (inferred from the screws by default).
        joint_names : sequence of str, optional
            n distinct names (default 'joint0', 'joint1', ...).
        frames : sequence of (name, body, (4, 4) placement), optional
            Named frames: the placement in body `body`'s frame (body -1: the ground).
        """
    @staticmethod
    def from_urdf(path_or_xml: typing.Any, locked: typing.Any = None, *, max_bytes: int = 67108864) -> Tree:
        """
        The whole kinematic tree of a URDF, fixed base.
        
        Every revolute, continuous and prismatic joint is a tree joint, in Pinocchio's order
        (depth first from the root, a link's child joints by name): that is the order of q.
        Fixed joints fold into their bodies, every link stays a named frame (the str targets of
        ``body=``), and the joints in ``locked`` (a dict name -> value, or names held at 0) are
        held. See :func:`screwjet.urdf_tree.tree_description` for the conventions and errors.
        """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def chain(self, tip: typing.Any, base: typing.Any = None) -> Chain:
        """
        The serial Chain along the path from `base` to `tip`.
        
        Parameters
        ----------
        tip : str or int
            A frame (link) name or a body index; the chain's tip frame.
        base : str or int, optional
            A frame or body on tip's path; the chain's base frame. Default: the ground (the root).
        
        Returns
        -------
        Chain
            Joint k is tree joint support(tip body)[k] after the base's body; its q is
            q[tree.support(...)] on those joints.
        """
    def support(self, body: typing.Any) -> tuple:
        """
        The joints that move body `body`, root first (increasing): its path's joints.
        """
    @property
    def dof(self) -> int:
        """
        Number of joints n (len(q)).
        """
    @property
    def frame_bodies(self) -> tuple:
        """
        The body carrying each named frame (-1: the ground), in the order of link_names.
        """
    @property
    def joint_names(self) -> tuple:
        """
        The joint names in the order of q.
        """
    @property
    def kinds(self) -> tuple:
        """
        Joint kinds, 'revolute' | 'prismatic' | 'helical', one per joint.
        """
    @property
    def leaves(self) -> tuple:
        """
        The joints without children: the ends of the branches (end effectors).
        """
    @property
    def link_names(self) -> tuple:
        """
        The names of the named frames (links), the str targets of body=.
        """
    @property
    def parents(self) -> tuple:
        """
        parents[r]: the joint whose body carries joint r (-1: the ground).
        """
class ScrewDerivatives:
    """
    The distinct nonzero partial derivatives of one order (compact form).
    
    Attributes
    ----------
    values : (6, m) array, or (B, 6, m) for a batch
        Column c is d^v X_i / dq_b1 ... dq_bv for the row c = (i, b_1, ..., b_v) of `index`,
        with X_i the joint screw in `frame` (rows (w, v)). Read-only.
    index : (m, order + 1) int64 array
        Rows (i, b_1, ..., b_v), 0-based, b sorted ascending; canonical order: i ascending,
        then b in lexicographic order (spatial) or colex order, comparing the largest index
        first (body, hybrid). spatial: b_v < i; body: b_1 > i; hybrid: every multiset.
    order, frame, dof, body
    dense() : the (6, n, n, ..., n) tensor.
    """
    def __getstate__(self) -> tuple:
        ...
    def __len__(self) -> int:
        """
        Number m of distinct entries.
        """
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def dense(self, max_bytes: int | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        The dense tensor D (6, n, n, ..., n) (or (B, 6, n, ...)), order trailing n-axes:
        D[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av, symmetric in the a's, zero outside the
        pattern. Its size is checked first: above max_bytes (default screwjet.get_memory_limit(),
        1 GiB) it raises ValueError and points to the compact form. Returns a new array.
        """
    @property
    def body(self) -> int | None:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def frame(self) -> str:
        ...
    @property
    def index(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def order(self) -> int:
        ...
    @property
    def values(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class FkDerivatives:
    """
    Distinct order-v partial derivatives of the target pose f(q).
    
    Attributes
    ----------
    values : (4, 4, m) array, or (B, 4, 4, m)
        [:, :, c] = d^v f / dq_b1 ... dq_bv for the row c = (b_1, ..., b_v) of `index`
        (last row zero). MATH.md §5: hat(S_b1) hat(S_b2) ... hat(S_bv) f for sorted b. Read-only.
    index : (m, v) int64 array
        Sorted multisets of joints (0-based), colex order; m = C(r + v - 1, v) for the r joints
        that move the target. Read-only.
    order, dof
    dense() : the (4, 4, n, ..., n) tensor.
    """
    def __getstate__(self) -> tuple:
        ...
    def __len__(self) -> int:
        """
        Number m of distinct entries.
        """
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def dense(self, max_bytes: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        The dense tensor (or (B, ...)), symmetric in the joint axes; its size is checked against max_bytes (default: the memory limit) first. Returns a new array.
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def index(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def order(self) -> int:
        ...
    @property
    def values(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class MassMatrixDerivatives:
    """
    Distinct order-v partial derivatives of the mass matrix M(q).
    
    Attributes
    ----------
    values : (n, n, m) array, or (B, n, n, m)
        [:, :, c] = d^v M / dq_b1 ... dq_bv for the row c = (b_1, ..., b_v) of `index`.
        Read-only.
    index : (m, v) int64 array
        Sorted multisets of joints (0-based), colex order (as FkDerivatives.index);
        m = C(n + v - 1, v). Read-only.
    order, dof
    dense() : the (n, n, n, ..., n) tensor D[i, j, a_1, ..., a_v] = d^v M_ij / dq_a1 ... dq_av,
        what mass_matrix_derivatives(..., compact=False) returns.
    """
    def __getstate__(self) -> tuple:
        ...
    def __len__(self) -> int:
        """
        Number m of distinct entries.
        """
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def dense(self, max_bytes: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        The dense tensor (or (B, ...)), symmetric in the joint axes; its size is checked against max_bytes (default: the memory limit) first. Returns a new array.
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def index(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def order(self) -> int:
        ...
    @property
    def values(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class Inertia:
    """
    Inertia of one rigid body, in its body frame.
    
    Parameters
    ----------
    mass : float
        m >= 0 (kg); m = 0 is a massless body (its inertia must then be 0).
    com : (3,) array
        Centre of mass c in the body frame (m).
    inertia : (3, 3) array
        Rotational inertia I_c about the centre of mass, body axes (kg m^2): symmetric positive
        semi-definite (0 for a point mass) with principal moments satisfying the triangle
        inequality I_1 + I_2 >= I_3 (the URDF <inertial> block, with its origin's rotation applied).
    
    Raises
    ------
    ValueError
        For a non-positive mass, non-finite numbers or an inertia that no rigid body has.
    
    Notes
    -----
    matrix() is the 6x6 M_r in (w, v) ordering at the body origin (MATH.md §7.5):
    [[I_c - m skew(c) skew(c), m skew(c)], [-m skew(c), m I]]. Pinocchio's Inertia.matrix()
    is the same matrix with (v, w) ordering.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, mass: float, com: numpy.typing.ArrayLike, inertia: numpy.typing.ArrayLike) -> None:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        (6, 6) M_r at the body origin, (w, v) ordering (MATH.md §7.5).
        """
    @property
    def com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) centre of mass, body frame.
        """
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) rotational inertia about the centre of mass, body axes.
        """
    @property
    def mass(self) -> float:
        """
        m (kg).
        """
class DynamicModel:
    """
    A chain or a tree with the inertia of each body and gravity.
    
    Parameters
    ----------
    chain : Chain or Tree
        The bodies: a Chain's (body r moved by joint r), or a Tree's (body r moved by tree
        joint r, q in tree.joint_names order); every dynamics function runs over the tree's
        parents (composite bodies, Newton-Euler on the tree).
    inertias : sequence of n Inertia
        inertias[r] is body r's, in body r's frame (the frame of body_poses(chain, q)[r]).
    gravity : (3,) array
        Gravity in the base (spatial) frame, default (0, 0, -9.81) as in URDF and Pinocchio.
    
    Immutable; may be shared by threads. Workspaces are pooled per model. Build one from a
    URDF with DynamicModel.from_urdf, from Pinocchio with screwjet.conventions.from_pinocchio.
    """
    @staticmethod
    def from_urdf(path_or_xml: typing.Any, base: typing.Any = None, tip: typing.Any = None, locked: typing.Any = None, gravity: numpy.typing.ArrayLike = (0.0, 0.0, -9.81), *, max_bytes: int = 67108864) -> DynamicModel:
        """
        The dynamic model of a URDF: the whole tree, or the serial chain base -> tip.
        
        Without base and tip: the model of Tree.from_urdf(path_or_xml, locked) (every moving joint,
        q in Pinocchio's joint order, tree.joint_names), each body's inertia the merge of its
        links' (fixed and locked links included, parallel-axis theorem). With tip (base defaults to
        the root link): the model of Chain.from_urdf(path_or_xml, base, tip, locked), the links
        below the tip and the locked branches merged into their bodies. Links without <inertial>
        are massless. The inertias are checked here (not when the URDF is read for kinematics):
        see :func:`screwjet.urdf_dynamics.urdf_bodies_and_inertias` for the tolerance and errors.
        """
    def __getstate__(self) -> tuple[int, tuple, tuple, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        ...
    def __init__(self, chain: typing.Any, inertias: typing.Any, gravity: numpy.typing.ArrayLike = (0.0, 0.0, -9.81)) -> None:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def chain(self) -> Chain:
        """
        A copy of the chain, for a model built from a Chain; ValueError for a model built from a Tree (use tree).
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def inertias(self) -> list[Inertia]:
        ...
    @property
    def tree(self) -> Tree:
        """
        A copy of the tree (for a model built from a Chain: the chain as a tree, parents r - 1, a frame 'tip').
        """
class LieClosure:
    """
    The smallest Lie subalgebra of se(3) containing a set of screws.
    
    Returned by :func:`lie_closure`. Immutable; its arrays are read-only views of the C++
    result (no copy per access).
    
    Attributes
    ----------
    dim : int
        Its dimension d (0..6, never 5).
    basis : (6, d) array
        Orthonormal basis (Euclidean norm on the (w, v) coordinates).
    kind : str
        The displacement subgroup it generates (Hervé): 'identity', 'revolute', 'prismatic',
        'helical', 'planar_translation', 'cylindrical', 'translation', 'spherical', 'planar',
        'pseudo_planar', 'schoenflies' or 'se3'.
    direction : (3,) array or None
        Unit axis direction (revolute, helical, cylindrical, schoenflies) or translation
        direction (prismatic); sign: largest component positive.
    point : (3,) array or None
        The point of the axis closest to the origin, w x v / |w|^2 (revolute, helical,
        cylindrical).
    pitch : float or None
        h = w.v / |w|^2 of the rotation generator (revolute and planar: 0.0; helical and
        pseudo_planar: nonzero).
    normal : (3,) array or None
        Unit plane normal (planar_translation, planar, pseudo_planar).
    centre : (3,) array or None
        The fixed point of a spherical subgroup: v_i = c x w_i for every element.
    rotation_rank : int
        r_w, the rank of the angular parts; dim - rotation_rank is the dimension of the
        pure translations it contains.
    tol : float
        The tolerance used.
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def basis(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (6, d), read-only.
        """
    @property
    def centre(self) -> numpy.typing.NDArray[numpy.float64] | None:
        """
        Fixed point of a spherical subgroup (3,), or None.
        """
    @property
    def dim(self) -> int:
        """
        Dimension d of the subalgebra.
        """
    @property
    def direction(self) -> numpy.typing.NDArray[numpy.float64] | None:
        """
        Unit axis or translation direction (3,), or None.
        """
    @property
    def kind(self) -> str:
        """
        The displacement subgroup (Hervé).
        """
    @property
    def normal(self) -> numpy.typing.NDArray[numpy.float64] | None:
        """
        Unit plane normal (3,), or None.
        """
    @property
    def pitch(self) -> float | None:
        """
        Pitch of the rotation generator (float), or None.
        """
    @property
    def point(self) -> numpy.typing.NDArray[numpy.float64] | None:
        """
        Point of the axis closest to the origin (3,), or None.
        """
    @property
    def rotation_rank(self) -> int:
        """
        Rank r_w of the angular parts.
        """
    @property
    def tol(self) -> float:
        """
        The tolerance used.
        """
class MotionSpace:
    """
    The span of the joint screws of a chain and their partial derivatives at q.
    
    Returned by :func:`motion_space`. Immutable; ``basis`` is a read-only view of the C++ result.
    
    Attributes
    ----------
    dim : int
    basis : (6, dim) array
        Orthonormal basis in the spatial frame.
    order : int
        Highest derivative order included (0: the joint screws only).
    tol : float
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def basis(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (6, dim) in the spatial frame, read-only.
        """
    @property
    def dim(self) -> int:
        """
        Dimension of the span.
        """
    @property
    def order(self) -> int:
        """
        Highest derivative order included.
        """
    @property
    def tol(self) -> float:
        """
        The tolerance used.
        """
class SingularityEscape:
    """
    Second-order analysis of a (possibly) singular configuration of a serial chain.
    
    Returned by :func:`singularity_escape`. Immutable; its matrices are read-only views of the
    C++ result (no copy per access), except ``forms``, a new read-only array on each access
    (the C++ result holds the c matrices apart).
    
    Attributes
    ----------
    task : str
        'pose' (spatial twists, 6 coordinates) or 'position' (a point, 3 coordinates).
    rank : int
        Rank of the spatial Jacobian (pose) or of the point's Jacobian (position).
    directions : (6, c) or (3, c) array
        Orthonormal basis of the complement of the image: the directions the tip cannot
        take at first order (c = 0 at a regular configuration). Ordered by the strength
        of their form on ker J (those with a zero form there last); a one-sided direction
        is flipped to point to the side that can be reached (its form on ker J is >= 0).
    forms : (c, n, n) array
        Symmetric matrices A with Q_u(x) = x^T A x over all joint displacements x, for each
        direction (after the flip); the boundary test uses ``kernel.T @ A @ kernel``.
    sides : tuple of str
        Per direction, the form on ker J (the workspace-boundary test, MATH.md §7.4):
        'two-sided' (indefinite: both +u and -u reachable at second order), 'one-sided'
        (semidefinite and nonzero: a workspace boundary, only +u reachable),
        'undetermined' (zero on ker J: third order is needed), 'unreachable' (ker J = {0}:
        every joint motion moves the tip along image J at first order, so no nearby
        configuration moves it along +-u alone; the tip moves on a manifold of dimension
        ``rank``).
    kernel : (n, n - rank) array
        Orthonormal basis of ker J.
    full_sides : tuple of str
        Secondary: the same classification of the form over **all** x (never
        'unreachable'). Not a boundary test: x outside ker J also moves the tip along
        image J, so the configurations it reaches are not on the line through the tip
        along u. A nonzero pose form has a zero diagonal ([S_i, S_i] = 0), so it is
        always 'two-sided' here.
    tol : float
    notes : tuple of str
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def directions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (rows, c) of the complement of image J, read-only.
        """
    @property
    def forms(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The forms A (c, n, n): a new read-only array on each access.
        """
    @property
    def full_sides(self) -> tuple:
        """
        Per direction, the form over all x classified (tuple of str).
        """
    @property
    def kernel(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (n, n - rank) of ker J, read-only.
        """
    @property
    def notes(self) -> tuple:
        """
        What was approximated or needs a higher order (tuple of str).
        """
    @property
    def rank(self) -> int:
        """
        Rank of the Jacobian.
        """
    @property
    def sides(self) -> tuple:
        """
        Per direction, the form on ker J classified (tuple of str).
        """
    @property
    def task(self) -> str:
        """
        'pose' or 'position'.
        """
    @property
    def tol(self) -> float:
        """
        The tolerance used.
        """
class Loop:
    """
    A single closed loop of one-DOF joints (MATH.md §7.2).
    
    It holds the C++ ``screwjet::Loop`` (built once) and its chain. Build one with
    :meth:`Loop.from_spatial`; ``Loop(chain, screws)`` takes a chain that must be the chain of
    the screws with home = I (``Chain.from_spatial(screws, I)``, within 1e-12 of it), and keeps
    that chain object.
    
    Attributes
    ----------
    chain : Chain
        The serial chain through all joints, from ground back to ground (home = I): the
        loop closes at q iff ``fk(chain, q) = I``.
    screws : (6, n) array
        The joint screws Y_i (w, v) in the spatial frame at the closed configuration q = 0
        (read-only view, no copy per access).
    n : int
        Number of joints.
    """
    @staticmethod
    def from_spatial(screws: numpy.typing.ArrayLike, home: numpy.typing.ArrayLike | None = None, tol: typing.Any = 1e-09) -> Loop:
        """
        A loop from its joint screws at a closed configuration.
        
        Parameters
        ----------
        screws : (6, n) array
            Y_i = (w_i, v_i) in the spatial frame, one per column, in the order the loop
            runs through the joints (ground, body 1, ..., body n - 1, ground). q = 0 is the
            configuration they describe: exp(Y_1 q_1) ... exp(Y_n q_n) = I at q = 0, so any
            set of screws is a closed loop at q = 0; the geometry (which configurations
            nearby close too) is what :func:`local_mobility` analyses.
        home : (4, 4) array, optional
            The pose of the last body at q = 0, if the screws come from a serial chain
            description: it must be the identity (the last body is ground).
        tol : float
            Tolerance of the check home = I, in (0, 1): rotation entries within tol, translation
            within tol * max(1, the largest |v_i|).
        
        Raises
        ------
        ValueError
            For an empty set of screws, a wrong shape, NaN/inf, screws a Chain rejects
            (axes not of unit length, zero screws), or a home pose that is not the identity
            ("the screws do not close the loop").
        """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, chain: typing.Any, screws: typing.Any) -> None:
        """
        A loop from its chain and screws, checked as from_spatial builds them.
        
        Raises
        ------
        ValueError
            For screws from_spatial rejects, a chain that is not a screwjet Chain, has another
            number of joints, or whose joint screws or home pose at q = 0 differ from the chain of
            the screws with home = I.
        """
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def chain(self) -> Chain:
        """
        The chain through all joints, home = I (a screwjet Chain).
        """
    @property
    def n(self) -> int:
        """
        Number of joints.
        """
    @property
    def screws(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The joint screws Y_i (6, n) at q = 0, read-only.
        """
class CompatibilityCondition:
    """
    One compatibility condition of the loop constraints (MATH.md §7.2).
    
    Found in ``LocalMobility.conditions``. Immutable; ``directions`` is a read-only view of the
    C++ result, ``forms`` a new read-only array on each access.
    
    Attributes
    ----------
    order : int
        k: the order-k constraint J q^(k) + F_k(q', ..., q^(k-1)) = 0.
    directions : (n, m) array
        The tangent directions q' it was evaluated on (all of ker J for the order-2 forms,
        a candidate branch otherwise; a subspace is checked on sample directions).
    residual : float
        The largest relative cokernel residual |P F_k| / max(|F_k|, c^k) found, after
        solving for the free parameters of q'', ..., q^(k-1) (c the largest joint screw
        norm, at least 1); at order 2 on ker J, the largest entry of the forms relative to
        the bracket size.
    satisfied : bool
        residual <= the tolerance (``LocalMobility.tol``).
    forms : (c, d1, d1) array or None
        Order 2 on ker J only: the symmetric matrices A_l of the quadratic forms
        a -> u_l^T F_2(K a) = a^T A_l a, u_l the cokernel basis, K the ker J basis.
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def directions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The tangent directions (n, m) it was evaluated on, read-only.
        """
    @property
    def forms(self) -> numpy.typing.NDArray[numpy.float64] | None:
        """
        Order 2 on ker J: the forms A_l (c, d1, d1), a new read-only array on each access; None otherwise.
        """
    @property
    def order(self) -> int:
        """
        The order k of the constraint.
        """
    @property
    def residual(self) -> float:
        """
        The largest relative cokernel residual.
        """
    @property
    def satisfied(self) -> bool:
        """
        residual <= tol.
        """
class LocalMobility:
    """
    Local (finite) mobility of a closed loop at a configuration.
    
    Returned by :func:`local_mobility`. Immutable; its matrices are read-only views of the C++
    result (no copy per access); ``conditions`` gives new CompatibilityCondition copies on each
    access.
    
    Attributes
    ----------
    first_order_dof : int
        dim ker J, the first-order (instantaneous) mobility.
    dof : int
        The local DOF: the largest dimension of a branch (0 if rigid).
    kind : str
        'regular' (one branch, all of ker J, or a rigid structure with ker J = 0),
        'bifurcation' (two or more branches), 'shaky' (dof < first_order_dof, at most one
        branch; includes infinitesimally mobile but rigid structures, dof 0), 'cone' (the
        local configuration space is a curved cone: a singular point that is not a union
        of smooth branches, e.g. a single indefinite order-2 form of rank >= 3 on ker J;
        ``dof`` is the cone's dimension, ``branches`` is empty, sampled lines in ``rulings``).
    branches : tuple of (n, d) arrays
        Orthonormal bases of the tangent spaces of the motion branches through q (the
        directions q' that satisfy every compatibility condition up to ``order``).
    rulings : (n, r) array
        Kind 'cone' only: unit tangent lines sampled on the cone that pass every order
        checked (r = 0 otherwise).
    kernel : (n, first_order_dof) array
        Orthonormal basis K of ker J.
    cokernel : (6, 6 - rank J) array
        Orthonormal basis of the complement of image J.
    conditions : tuple of CompatibilityCondition
        Every condition evaluated, by order.
    order : int
    tol : float
    notes : tuple of str
        What was approximated (see :func:`local_mobility`, Notes).
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def branches(self) -> tuple:
        """
        Orthonormal bases (n, d) of the branches' tangent spaces (tuple of read-only views).
        """
    @property
    def cokernel(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (6, 6 - rank J) of the complement of image J, read-only.
        """
    @property
    def conditions(self) -> tuple:
        """
        Every condition evaluated, by order (new copies on each access).
        """
    @property
    def dof(self) -> int:
        """
        The largest dimension of a branch.
        """
    @property
    def first_order_dof(self) -> int:
        """
        dim ker J.
        """
    @property
    def kernel(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Orthonormal basis (n, first_order_dof) of ker J, read-only.
        """
    @property
    def kind(self) -> str:
        """
        'regular', 'bifurcation', 'shaky' or 'cone'.
        """
    @property
    def notes(self) -> tuple:
        """
        What was approximated (tuple of str).
        """
    @property
    def order(self) -> int:
        """
        Highest order checked.
        """
    @property
    def rulings(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Kind 'cone': sampled unit tangent lines (n, r), read-only.
        """
    @property
    def tol(self) -> float:
        """
        The tolerance used.
        """
class Mechanism:
    """
    One-DOF joints between bodies, with any number of closed loops (MATH.md §9).
    
    Joint i connects bodies ``joints[i] = (a, b)`` and moves body b relative to body a about
    its spatial screw ``screws[:, i]`` (w, v), given at the reference configuration q = 0,
    which closes every loop. Bodies are the integers the joints name; ``ground`` is fixed.
    The loops are a cycle basis of the joint graph: a spanning tree grown breadth-first from
    the ground leaves L = n - N + 1 joints, each closing one loop.
    
    Attributes
    ----------
    dof : int
        n, the number of joints (the length of q).
    bodies : int
        N, the number of bodies, the ground included.
    ground : int
    joints : tuple of (int, int)
    screws : (6, n) array
        Read-only view.
    loops : tuple of tuples of (joint, sign)
        Each loop in traversal order; sign +1 when the loop runs from the joint's first body
        to its second. Rows 6l..6l+5 of the constraint Jacobian are loop l's.
    tree_joints : tuple of int
        The joints of the spanning tree (the others close one loop each).
    """
    @staticmethod
    def from_tree(tree: typing.Any, closures: typing.Any, closure_kinds: typing.Any = None) -> Mechanism:
        """
        A kinematic tree closed by cut joints (MATH.md §9).
        
        Tree joint r becomes mechanism joint r, between mechanism bodies parents[r] + 1 and r + 1
        (tree body b is mechanism body b + 1; the ground, tree body -1, is body 0); closure k becomes
        joint tree.dof + k. The tree's q = 0 is the reference configuration of every loop.
        
        Parameters
        ----------
        tree : Tree
        closures : sequence of (body_a, body_b, screw)
            One cut joint per entry: it moves body_b relative to body_a about ``screw``, its spatial
            screw (w, v), shape (6,), at the tree's q = 0. A body is a link (frame) name of the tree
            (the body carrying that frame) or a tree body index, -1 for the ground.
        closure_kinds : sequence of str, optional
            "revolute", "prismatic" or "helical" per closure, checked against its screw.
        
        Raises
        ------
        ValueError
            Naming ``closures[k]`` for an unknown link, a body out of -1..tree.dof - 1, a cut joint
            from a body to itself, or a screw that is not a joint screw.
        """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, joints: typing.Any, screws: numpy.typing.ArrayLike, ground: typing.Any = 0, kinds: typing.Any = None) -> None:
        """
        A mechanism from its joints and their screws at a closed configuration.
        
        Parameters
        ----------
        joints : sequence of (int, int)
            The two bodies of each joint (numbers >= 0, different).
        screws : (6, n) array
            Spatial joint screws (w, v) at q = 0.
        ground : int
        kinds : sequence of str, optional
            "revolute", "prismatic" or "helical" per joint, checked against the screws.
        
        Raises
        ------
        ValueError
            For a joint from a body to itself, a body not connected to the ground, screws of the
            wrong shape or not joint screws, kinds that contradict them.
        """
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def close(self, q_guess: numpy.typing.ArrayLike, fixed: typing.Any = None, tol: typing.Any = 1e-12, max_iterations: typing.Any = 50) -> numpy.typing.NDArray[numpy.float64]:
        """
        A configuration near q_guess that closes every loop, the joints in `fixed` held.
        
        Gauss-Newton on the free joints (each step the minimum-norm least-squares solution).
        
        Parameters
        ----------
        q_guess : (n,) array
        fixed : sequence of int, optional
            Joints held at their guessed values (the inputs of a parallel robot).
        tol : float
            Converged when every residual entry is within tol (rotation) and tol times the loops'
            length scale (translation).
        max_iterations : int
        
        Raises
        ------
        ValueError
            When it does not converge (no closed configuration near q_guess with those joints
            held), with the final residual.
        """
    def closure_residual(self, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        (6 L,) array: rows 6l..6l+5 are log(f_l(q)), loop l's closing error as a twist
        (w, v) in the ground frame (zero iff the loop closes).
        """
    def constraint_jacobian(self, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        (6 L, n) array J: rows 6l..6l+5, column j = s_j S_j(q), the spatial screw of joint
        j in loop l with its traversal sign (zero when j is not in loop l); J q' = 0 is the
        first-order closure condition.
        """
    def path_to(self, body: typing.Any) -> tuple:
        """
        The spanning-tree path from the ground to `body`, as (joint, sign) pairs, ground first.
        """
    @property
    def bodies(self) -> int:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def ground(self) -> int:
        ...
    @property
    def joints(self) -> tuple:
        ...
    @property
    def loops(self) -> tuple:
        ...
    @property
    def screws(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def tree_joints(self) -> tuple:
        ...
class ClosureDerivatives:
    """
    Every joint's time derivatives along a mechanism's motion, and its output body's twists.
    
    Attributes
    ----------
    joints : (K, n) array
        Row m - 1 is q^(m) of every joint (q', q'', ...), read-only.
    body_twists : (K, 6) array
        Row m - 1 is d^(m-1) V / dt^(m-1) of the output body's spatial twist V = (w, v): its
        twist, acceleration, jerk, ... (zeros without a body), read-only.
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def body_twists(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def joints(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class MechanismSingularities:
    """
    The singularities of a mechanism at a configuration for a set of inputs (MATH.md §9).
    
    Attributes
    ----------
    rank : int
        Rank of the stacked constraint Jacobian J (6 L x n).
    passive_rank, passive_count : int
        Rank of J_P (the passive joints' columns) and the number of passive joints.
    configuration_space : bool
        The mechanism's own motion is not regular here (a bifurcation, shaky or cone point).
    forward : bool
        Type II: with the inputs locked the mechanism is not held at first order
        (passive_rank < passive_count); ``locked_mobility.dof`` says whether it really moves.
    inverse : bool
        Type I: a motion moves the inputs with the output body at rest.
    mobility, locked_mobility : LocalMobility
        The local mobility of the mechanism, and with its inputs locked.
    findings : tuple of str
    """
    def __getstate__(self) -> tuple:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    @property
    def configuration_space(self) -> bool:
        ...
    @property
    def findings(self) -> tuple:
        ...
    @property
    def forward(self) -> bool:
        ...
    @property
    def inverse(self) -> bool:
        ...
    @property
    def locked_mobility(self) -> LocalMobility:
        ...
    @property
    def mobility(self) -> LocalMobility:
        ...
    @property
    def passive_count(self) -> int:
        ...
    @property
    def passive_rank(self) -> int:
        ...
    @property
    def rank(self) -> int:
        ...
def _keyword_front_targets() -> dict:
    """
    {name: the pybind11 function behind the keyword front of that name} (for benchmarks).
    """
def _pooled_bytes() -> int:
    """
    Private: bytes held by the idle pooled workspaces of all chains and models (kept within
    get_memory_limit()); for tests of the workspace pools.
    """
def _quadric_cone(forms: typing.Any, tol: typing.Any) -> tuple[list, int, str]:
    """
    Private: the common zero set of quadratic forms a^T A_l a on R^m as a union of
    subspaces (the order-2 step of local_mobility); returns (spaces, cone_dim, note), spaces a
    list of read-only (m, d) arrays.
    """
def ad_matrix(X: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    ad(X) = [[skew(w), 0], [skew(v), skew(w)]], 6x6, with [X, Y] = ad(X) Y.
    """
def adjoint_matrix(T: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Ad(C) = [[R, 0], [skew(p) R, R]] of a 4x4 pose: hat(Ad(C) X) = C hat(X) C^-1.
    """
def body_poses(chain: typing.Any, q: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Poses C_r(q) of every body.
    
    Returns
    -------
    (n, 4, 4) or (B, n, 4, 4) array (new); [r] is the body moved by joint r (a Tree: every body).
    """
def classify_singularities(mechanism: typing.Any, q: numpy.typing.ArrayLike, inputs: typing.Any, body: str | int | typing.Sequence[str | int] | None, order: int = 3, tol: typing.Any = 1e-08, closure_tol: typing.Any = 1e-09) -> MechanismSingularities:
    """
    Configuration-space, forward (type II) and inverse (type I) singularities (MATH.md §9).
    
    Parameters
    ----------
    mechanism : Mechanism
    q : (n,) array
        A configuration that closes every loop.
    inputs : sequence of int
        The input (actuated) joints.
    body : int
        The output body (the platform).
    order : int
        Order of the local mobility analyses (the mechanism's, and with the inputs locked).
    
    Returns
    -------
    MechanismSingularities
    """
def closure_derivatives(mechanism: typing.Any, q: numpy.typing.ArrayLike, inputs: typing.Any = None, input_derivatives: typing.Any = None, *, body: str | int | typing.Sequence[str | int] | None = None, inputs_from_output: typing.Any = None, tol: typing.Any = 1e-08, closure_tol: typing.Any = 1e-09) -> ClosureDerivatives:
    """
    Every joint's q', ..., q^(K) from the closure conditions of every order (MATH.md §9).
    
    J_P q_P^(k) = -J_I q_I^(k) - F_k(q', ..., q^(k-1)) per order, over the stacked loops.
    
    Parameters
    ----------
    mechanism : Mechanism
    q : (n,) array
        A configuration that closes every loop.
    inputs : sequence of int
        The input joints.
    input_derivatives : (K, len(inputs)) array
        Row m - 1 holds the inputs' q^(m) (velocities, accelerations, jerks, ...).
    body : int, optional
        The output body: its twist and their derivatives go to ``body_twists``.
    inputs_from_output : (K, 6) array, optional
        The inverse problem: the output body's spatial twist (w, v) and its derivatives
        (row m - 1 = d^(m-1) V / dt^(m-1)); every joint's derivatives follow (needs body=).
    tol, closure_tol : float
    
    Returns
    -------
    ClosureDerivatives
    
    Raises
    ------
    ValueError
        At a forward (type II) singularity (the inputs do not determine the motion), for
        input derivatives no motion has (dependent inputs); for inputs_from_output at an
        inverse (type I) or configuration-space singularity, or an output motion the mechanism
        cannot have; for a q that does not close a loop.
    """
def coriolis_matrix(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, form: typing.Any = 'lie', num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Coriolis/centrifugal matrix C(q, q'): the motion equations are M q'' + C q' + g = tau.
    
    Parameters
    ----------
    model : DynamicModel
    q, qd : (n,) or (B, n) arrays (the same shape)
    form : {'lie', 'christoffel'}
        'lie' (default): the Lie-group form of MATH.md §7.5,
        C = sum_r J_r^T (M_r dJ_r/dt - ad(V^b_r)^T M_r J_r), with body Jacobians J_r and body
        twists V^b_r = J_r q'.
        'christoffel': C_ij = sum_k Gamma_ijk q'_k with the Christoffel symbols
        Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2, for which M' - 2C is
        skew-symmetric (passivity) and d(C q')/dq' = 2C; Pinocchio's computeCoriolisMatrix.
    
    Returns
    -------
    (n, n) array (or (B, n, n)). Both forms give the same C q' (the Coriolis and centrifugal
    torques); they differ by a matrix that vanishes on q'. Computed in O(n^2) by suffix sums
    over the bodies in the spatial frame (see dynamics.hpp).
    """
def derivative_index(n: int, order: int, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial') -> numpy.typing.NDArray[numpy.int64]:
    """
    The (m, order + 1) rows (i, b_1, ..., b_v), ordered as ScrewDerivatives.index.
    """
def entry_count(n: int, order: int, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial') -> int:
    """
    Number of distinct nonzero order-`order` entries for n joints: C(n + v - 1, v + 1)
    (spatial, body) or n C(n + v - 1, v) (hybrid); n for order 0.
    """
def exp_screw(X: numpy.typing.ArrayLike, t: float) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    exp(hat(X) t) in closed form for a joint screw X: unit w (revolute, helical: Rodrigues)
    or w = 0 and unit v (prismatic: translation v t). Returns (4, 4).
    """
def fk(chain: typing.Any, q: numpy.typing.ArrayLike, num_threads: int = 1, body: str | int | typing.Sequence[str | int] | None = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Tip pose f(q), or the pose of a target body.
    
    Parameters
    ----------
    chain : Chain or Tree
    q : (n,) or (B, n) array
    num_threads : int
        Worker threads for a batch (each with its own workspace; the GIL is released).
    body : int, str or list, optional
        Chain: body r (0-based) instead of the tip. Tree (required): a frame (link) name, a body
        index, or a list of them (the result gets a leading axis per target).
    
    Returns
    -------
    (4, 4) or (B, 4, 4) array (new); (T, ...) for T targets.
    """
def fk_derivatives(chain: typing.Any, q: numpy.typing.ArrayLike, order: int, body: str | int | typing.Sequence[str | int] | None = None, num_threads: int = 1) -> FkDerivatives | list[FkDerivatives]:
    """
    Partial derivatives of order `order` of the target pose f(q) (MATH.md §5).
    
    d^v f / dq_b1 ... dq_bv = hat(S_b1) hat(S_b2) ... hat(S_bv) f for b sorted ascending,
    one 3 x 4 cross-product block per distinct multiset. Returns FkDerivatives.
    
    On a Tree, body= (required) is a link name, a body index or a list of them (a list of
    results): the target's path chain's derivatives (joints off the path do not move it), values
    over the path's multisets, index in tree joint numbers (each path joint renamed to its tree
    joint; the rows stay sorted), dof and dense() the tree's (zero off the path).
    """
def fk_taylor(chain: typing.Any, q: numpy.typing.ArrayLike, dq: numpy.typing.ArrayLike, order: int, body: str | int | typing.Sequence[str | int] | None = None, terms: typing.Any = False) -> numpy.typing.NDArray[numpy.float64]:
    """
    Order-k Taylor polynomial of the target pose: an approximation of f(q + dq).
    
    From the exact shift identity f(q + d) = exp(hat(S_0) d_0) ... exp(hat(S_{n-1}) d_{n-1}) f(q)
    (MATH.md §5), every exponential truncated and the product truncated at total degree k.
    The error falls like |dq|^(k+1).
    
    Parameters
    ----------
    chain : Chain
    q : (n,) array
    dq : (n,) or (B, n) array
    order : int
        0..screwjet.MAX_ORDER.
    body : int, str or list, optional
        Target body (default: the tip). Tree (required): a link name, a body index or a list
        of them (a leading axis per target); the target's path chain's polynomial in the
        path's entries of dq (joints off the path do not move it).
    terms : bool
        Return the homogeneous parts by degree, (k + 1, 4, 4), instead of their sum.
    
    Returns
    -------
    (4, 4) (or (B, 4, 4), or (k + 1, 4, 4) with terms=True).
    """
def forward_dynamics(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, tau: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Forward dynamics q'' = M(q)^-1 (tau - C(q, q') q' - g(q)).
    
    Parameters
    ----------
    model : DynamicModel
    q, qd, tau : (n,) or (B, n) arrays (the same shape)
    
    Returns
    -------
    (n,) array (or (B, n)): the joint accelerations; inverse_dynamics(model, q, qd, result)
    gives tau back. One Newton-Euler pass for the bias C q' + g, M by composite bodies and a
    Cholesky solve (Pinocchio's aba gives the same numbers).
    """
def forward_dynamics_derivatives(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, tau: numpy.typing.ArrayLike, num_threads: int = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Partial derivatives of the forward dynamics: (dq''/dq, dq''/dq', dq''/dtau).
    
    Parameters
    ----------
    model : DynamicModel
    q, qd, tau : (n,) or (B, n) arrays (the same shape)
    
    Returns
    -------
    tuple (dqdd_dq, dqdd_dqd, dqdd_dtau) of (n, n) arrays (or (B, n, n)): [i, k] =
    d q''_i / dq_k, d q''_i / dq'_k and d q''_i / dtau_k, at q'' = forward_dynamics(model, q,
    qd, tau); dqdd_dtau = M(q)^-1 (Pinocchio's computeABADerivatives).
    
    Notes
    -----
    Analytic, from the identity inverse_dynamics(q, q', forward_dynamics(q, q', tau)) = tau
    differentiated: dq''/dq = -M^-1 dtau/dq and dq''/dq' = -M^-1 dtau/dq', with the
    inverse-dynamics derivatives (inverse_dynamics_derivatives) taken at that q''. One
    Newton-Euler pass gives the bias, M (composite bodies) and q''; one Cholesky solve over
    [-dtau/dq, -dtau/dq', I] gives the three blocks. Raises ValueError where M(q) is singular
    (as forward_dynamics).
    """
def get_memory_limit() -> int:
    """
    Bytes allowed for a workspace or tensor growing like n^order (default 1 GiB).
    """
def gravity_torques(model: typing.Any, q: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Gravity torques g(q) = dU/dq, U the potential energy -sum_r m_r gravity . c_r(q).
    
    Parameters
    ----------
    model : DynamicModel
    q : (n,) or (B, n) array
    
    Returns
    -------
    (n,) array (or (B, n)): the torques that hold the chain still at q (Pinocchio's
    computeGeneralizedGravity).
    """
def hat(X: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    hat(X) = [[skew(w), v], [0, 0]] of a (6,) screw X = (w, v). Returns (4, 4).
    """
def inverse_dynamics(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, qdd: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Inverse dynamics tau = M(q) q'' + C(q, q') q' + g(q), recursive Newton-Euler in O(n).
    
    Parameters
    ----------
    model : DynamicModel
    q, qd, qdd : (n,) or (B, n) arrays (the same shape)
    
    Returns
    -------
    (n,) array (or (B, n)) of joint torques (forces for prismatic joints). Forward pass
    V_r = V_{r-1} + S_r q'_r, A_r = A_{r-1} + S_r q''_r + [V_r, S_r] q'_r from A = (0, -g);
    F_r = M^s_r A_r - ad(V_r)^T M^s_r V_r; tau_i = S_i . sum_{r >= i} F_r (spatial frame;
    Pinocchio's rnea).
    """
def inverse_dynamics_derivatives(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, qdd: numpy.typing.ArrayLike, num_threads: int = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Partial derivatives of the inverse dynamics: (d tau / dq, d tau / dq').
    
    Parameters
    ----------
    model : DynamicModel
    q, qd, qdd : (n,) or (B, n) arrays (the same shape)
    
    Returns
    -------
    tuple (dtau_dq, dtau_dqd) of (n, n) arrays (or (B, n, n)): [i, k] = d tau_i / dq_k and
    d tau_i / dq'_k (Pinocchio's computeRNEADerivatives; d tau / dq'' is mass_matrix). Analytic,
    O(n^2): joint k turns the bodies beyond it by S_k, so dS_i/dq_k = [S_k, S_i] (MATH.md §4) and
    the Newton-Euler quantities change by brackets (see dynamics.hpp).
    d tau / dq' = 2 coriolis_matrix(..., form='christoffel').
    """
def inverse_dynamics_second_derivatives(model: typing.Any, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, qdd: numpy.typing.ArrayLike, num_threads: int = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Second-order partial derivatives of the inverse dynamics, and dM / dq.
    
    Parameters
    ----------
    model : DynamicModel
    q, qd, qdd : (n,) or (B, n) arrays (the same shape)
    
    Returns
    -------
    tuple (d2tau_dq2, d2tau_dqd2, d2tau_dq_dqd, dM_dq) of (n, n, n) arrays (or (B, n, n, n)):
    [i, j, k] = d^2 tau_i / dq_j dq_k, d^2 tau_i / dq'_j dq'_k, d^2 tau_i / dq_j dq'_k and
    dM_ij / dq_k. d2tau_dq2 and d2tau_dqd2 are symmetric in (j, k), dM_dq in (i, j);
    d2tau_dqd2 depends on q only, and the second derivatives in q'' vanish (d tau / dq'' = M).
    
    Notes
    -----
    Analytic, O(n^3) (the size of the result): the first-order forms of
    inverse_dynamics_derivatives differentiated once more with the bracket rules
    dS_i/dq_j = [S_j, S_i] (MATH.md §7.6). Pinocchio's C++ ComputeRNEASecondOrderDerivatives
    computes the same four tensors.
    """
def inverse_dynamics_time_derivatives(model: typing.Any, qs: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    tau, tau', ..., tau^(k) of the inverse dynamics along a joint trajectory.
    
    Parameters
    ----------
    model : DynamicModel
    qs : (k + 3, n) or (B, k + 3, n) array
        Rows q, q', q'', ..., q^(k+2) at one instant, k = 0..screwjet.MAX_ORDER.
    
    Returns
    -------
    (k + 1, n) array (or (B, k + 1, n)): row l = d^l tau / dt^l; row 0 is
    inverse_dynamics(model, q, q', q'').
    
    Notes
    -----
    The Newton-Euler recursion differentiated in time with the Leibniz rule, on the twist
    derivatives of MATH.md §6 (S_i^(m), V_i^(l)): (M^s)' = -(ad(V)^T M^s + M^s ad(V)),
    h = M^s V, F = h' + M^s (0, -g), tau_i^(l) = sum_j C(l, j) S_i^(j) . Fc_i^(l-j).
    """
def inverse_kinematics_derivatives(chain: typing.Any, q: numpy.typing.ArrayLike, twists: numpy.typing.ArrayLike, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, null_space: numpy.typing.ArrayLike | None = None, mode: typing.Any = 'exact', rcond: float = 1e-10) -> numpy.typing.NDArray[numpy.float64]:
    """
    Higher-order inverse kinematics: the joint derivatives that realise desired twists.
    
    Order m of the twist recursion reads V^(m-1) = J q^(m) + F_m(q', ..., q^(m-1)), so
    q^(m) = J^+ (V^(m-1) - F_m) + (I - J^+ J) z_m, solved for m = 1..K in turn.
    
    Parameters
    ----------
    chain : Chain
    q : (n,) array
    twists : (K, 6) array
        Row m is the desired d^m V / dt^m of the target in `frame` (twist, acceleration, ...).
    frame : {'spatial', 'body', 'hybrid'} or Frame
    body : int, str or list, optional
        Target body (default: the tip). Tree (required): a link name, a body index or a list
        of them (a leading axis per target): the target's path chain solves for the path's
        joints; the joints off the path (zero columns of J, so in ker J) get z_m, or 0.
    null_space : (K, n) array, optional
        z_m for a redundant chain: adds (I - J^+ J) z_m to q^(m) (self-motion).
    mode : {'exact', 'least_squares'}
        exact: J must have rank 6 (else ValueError); least_squares: the minimum-norm
        least-squares solution with a truncated pseudo-inverse, for singular or short chains.
    rcond : float
        Singular values below rcond * sigma_max count as zero.
    
    Returns
    -------
    (K, n) array: row m - 1 is q^(m), i.e. q', q'', ..., q^(K).
    """
def jacobian(chain: typing.Any, q: numpy.typing.ArrayLike, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    The joint screws at q: the columns of the Jacobian of the target frame (MATH.md §3).
    
    Parameters
    ----------
    chain : Chain
    q : (n,) or (B, n) array
    frame : {'spatial', 'body', 'hybrid'} or Frame
        spatial: S_i = Ad(C_i) X_i (Pinocchio WORLD); body: Ad(F^-1) S_i in the target frame F
        (LOCAL); hybrid: (w_i, v_i + w_i x p), the target origin p with spatial axes
        (LOCAL_WORLD_ALIGNED). Pinocchio's names and pin.ReferenceFrame values are accepted too.
    body : int, str or list, optional
        Target body r (0-based): only joints 0..r move it, columns i > r are zero. Default: the tip.
        Tree (required): a frame (link) name, a body index or a list of them; columns off the
        target's path are zero, and a list gives a leading axis per target.
    num_threads : int
    
    Returns
    -------
    (6, n) or (B, 6, n) array (new), rows (w, v): the twist of the target is J @ q'.
    """
def jacobian_derivative(chain: typing.Any, q: numpy.typing.ArrayLike, order: int, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, max_bytes: int | None = None, num_threads: int = 1, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Dense derivative of the Jacobian: screw_derivatives(...).dense() in one call.
    
    Returns D of shape (6, n, n, ..., n) (order trailing n-axes; (B, ...) for a batch) with
    D[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av. Order 1 is the kinematic Hessian:
    D[:, i, j] = d J[:, i] / dq_j. Raises ValueError above max_bytes (default: the memory limit).
    out: an array of exactly that shape (writeable, C-contiguous float64, not overlapping q) to
    write D into and return instead of a new one; max_bytes does not apply to it. Reusing it
    across calls spares the page faults of a fresh large array.
    On a Tree, body= (required) is a link name, a body index or a list of them (a leading axis
    per target); the axes are the tree's joints, zero off the target's path.
    """
def jacobian_time_derivatives(chain: typing.Any, qs: numpy.typing.ArrayLike, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Time derivatives J, J', J'', ... of the target Jacobian along a joint motion.
    
    Parameters
    ----------
    chain : Chain
    qs : (k + 1, n) or (B, k + 1, n) array
        Rows q, q', ..., q^(k).
    frame : {'spatial', 'body', 'hybrid'} or Frame
    body : int, optional
    
    Returns
    -------
    (k + 1, 6, n) array (or (B, ...)): [m] = d^m J / dt^m in the frame; [0] is J, [1] is J'
    (Pinocchio's getFrameJacobianTimeVariation in WORLD, LOCAL, LOCAL_WORLD_ALIGNED).
    """
def lie_bracket(X1: typing.Any, X2: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Lie bracket [X1, X2] = (w1 x w2, w1 x v2 + v1 x w2) = ad(X1) X2 (MATH.md §1).
    """
def lie_closure(screws: typing.Any, tol: typing.Any = 1e-09) -> LieClosure:
    """
    The smallest Lie subalgebra of se(3) containing the given screws (MATH.md §7.3).
    
    Parameters
    ----------
    screws : (6, n) array
        Screws (w, v), one per column, n >= 1 (a single (6,) screw is accepted). Zero
        columns are allowed (they generate nothing).
    tol : float
        Relative tolerance of every rank decision, in (0, 1). The input's span counts singular
        values above ``tol * s_max`` (s_max the largest singular value of the input); a bracket of
        two basis screws (orthonormal, so of size <= 2) adds a direction when its component
        outside the current span exceeds ``tol``; the angular rank counts singular values of
        the basis's angular rows above ``tol``; a pitch counts as zero when
        ``|h| <= tol * max(1, |v| / |w|)``. Input that is exact up to rounding needs nothing;
        for noisy screws set ``tol`` well above the noise (e.g. noise 1e-6: tol 1e-4). The
        Euclidean norm of (w, v) mixes angle and length: use lengths of order 1 (e.g. metres
        for a robot arm) or rescale them.
    
    Returns
    -------
    LieClosure
        ``dim``, the orthonormal ``basis`` (6, dim), ``kind`` and the parameters of the
        subgroup (see :class:`LieClosure`).
    
    Raises
    ------
    ValueError
        For input that is not a (6, n) array with n >= 1, contains NaN/inf, or for a bad tol;
        and if the numerical closure is no subalgebra (dimension 5, or an angular rank of 2),
        which only happens when tol does not fit the noise of the input.
    
    Notes
    -----
    Method: an orthonormal basis of the span (SVD), then the brackets
    ``[X1, X2] = (w1 x w2, w1 x v2 + v1 x w2)`` (MATH.md §1) of all basis pairs are added and
    the basis recomputed, until the dimension stops growing (at most six rounds).
    Classification by d and the rank r_w of the angular parts (d - r_w pure translations):
    
    - d = 0: identity; d = 1: prismatic (r_w = 0), else revolute or helical by the pitch
      h = w.v / |w|^2, axis point w x v / |w|^2;
    - d = 2: planar_translation (r_w = 0, normal t1 x t2) or cylindrical (r_w = 1);
    - d = 3: translation (r_w = 0), spherical (r_w = 3, centre c with v_i = c x w_i), planar
      or pseudo_planar (r_w = 1: the rotation generator modulo the translations has zero or
      nonzero pitch);
    - d = 4: schoenflies (r_w = 1, the direction of its rotations); d = 6: se3.
    """
def local_mobility(loop: typing.Any, q: numpy.typing.ArrayLike, order: int = 3, tol: typing.Any = 1e-08, closure_tol: typing.Any = 1e-09, locked: typing.Any = None) -> LocalMobility:
    """
    Higher-order local mobility of a closed loop or a mechanism at q (MATH.md §7.2, §9).
    
    Parameters
    ----------
    loop : Loop or Mechanism
        A Mechanism is analysed on the stacked constraints of all its loops (J is 6 L x n).
    q : (n,) array
        A closed configuration: fk(loop.chain, q) = I within ``closure_tol`` (every loop's for a
        Mechanism).
    order : int
        Highest order of the loop constraints to check, 1..screwjet.MAX_ORDER + 1 (default 3).
    tol : float
        Relative tolerance of every decision, in (0, 1): rank of J (singular values above
        ``tol * s_max``), vanishing of the order-2 forms (relative to the size of the
        brackets max_ij |S_i||S_j|), and of the cokernel residuals |P F_k| relative to
        max(|F_k|, c^k) (c the largest joint screw norm, at least 1).
    closure_tol : float
        Rotation entries of fk(q) within closure_tol of I, translation within
        closure_tol * max(1, largest |v_i|).
    locked : sequence of int, optional
        Joints held still (their columns removed): with a parallel robot's inputs locked, is
        the platform rigid, shaky or mobile? Every basis of the result keeps n rows (the
        locked rows are zero).
    
    Returns
    -------
    LocalMobility
        ``first_order_dof``, ``dof``, ``kind``, ``branches``, the bases ``kernel`` and
        ``cokernel`` and the ``conditions`` evaluated at each order.
    
    Raises
    ------
    ValueError
        If loop is not a Loop, q has the wrong shape or NaN/inf, q does not close the loop,
        order/tol are out of range, the Jacobian overflows to inf/NaN, the forms exceed
        ``screwjet.set_memory_limit``, or a search over more than 8 dimensions is needed.
    
    Notes
    -----
    With K (n, d1) a basis of ker J and u_l (l = 1..c) a basis of the complement of
    image J:
    
    1. **Order 2.** The quadratic forms a -> u_l^T F_2(K a), F_2(x) = sum_{j<i} [S_j, S_i]
       x_j x_i (MATH.md §6, equal to ``twist_derivatives(chain, [q, x, 0])[1]``). If they
       all vanish the whole ker J passes order 2; d1 = 1 and a nonzero form: rigid;
       d1 = 2: the exact common real root lines of the binary forms; d1 >= 3: the common
       zero set as a union of subspaces, found by least squares on the unit sphere from
       deterministic starts and merged where all forms vanish on the span (polarization).
    2. **Orders 3..order**, per candidate (each direction of a subspace candidate is checked
       on sample directions): q'' = -J^+ F_2(x) + K z_2 and the order-3 condition
       P F_3(x, q'') = 0 is affine in z_2; its linear part comes from evaluating it at the
       unit vectors (exact, the map being affine), and it is solvable iff the residual of the
       least-squares solution vanishes. Higher orders likewise with the newest parameter;
       when the minimum-norm choices of the earlier ones leave a residual, all parameters
       are solved for jointly (the conditions are polynomial in them) by nonlinear least
       squares (Levenberg-Marquardt) before a failure is declared. A subspace candidate that
       fails is searched for directions that pass (least squares on its unit sphere, then
       merging). A single independent nonzero form B (d1 >= 3) is solved exactly by its
       eigenvalues: definite: rigid at order 2; semidefinite: its kernel; indefinite of rank 2:
       two hyperplanes; indefinite of rank >= 3: an irreducible curved cone of dimension
       d1 - 1 (kind 'cone'), whose sampled rulings are checked at the higher orders. Two or
       more independent forms need the sphere search, whose cost grows like d1^5: refused
       (ValueError) for d1 > 8, as is the search of a failing candidate of dimension > 8.
    3. Kind: regular (a single branch, all of ker J), bifurcation (two or more branches),
       shaky (dof < first_order_dof, at most one branch), cone (a curved cone).
    
    Limits: a branch passing every order up to ``order`` is reported as mobile, a
    necessary condition (a loop rigid at order ``order + 1`` or beyond is reported mobile:
    raise ``order``); for d1 >= 3 and for subspace candidates failing at order >= 3 the
    zero set is found by sampling and local search, so a branch whose tangent set is a
    curved cone (not a finite union of subspaces) is reported as the sampled lines it
    contains, with a note; a subspace is accepted when its sample directions pass.
    """
def mass_matrix(model: typing.Any, q: numpy.typing.ArrayLike, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Joint-space mass (inertia) matrix M(q) = sum_r J_r^T M_r J_r (MATH.md §7.5).
    
    Parameters
    ----------
    model : DynamicModel
    q : (n,) or (B, n) array
    
    Returns
    -------
    (n, n) array (or (B, n, n)), symmetric positive definite. J_r is body r's body Jacobian
    (jacobian(chain, q, 'body', body=r)); computed by composite rigid bodies,
    M_ij = S_i^T Ic_j S_j (i <= j), in O(n^2) (Pinocchio's crba).
    """
def mass_matrix_derivatives(model: typing.Any, q: numpy.typing.ArrayLike, order: int = 1, compact: bool = False, num_threads: int = 1) -> typing.Any:
    """
    Partial derivatives of order v of the mass matrix, from the screw derivatives.
    
    Parameters
    ----------
    model : DynamicModel
    q : (n,) or (B, n) array
    order : int
        v in 1..screwjet.MAX_ORDER.
    compact : bool
        False (default): the dense tensor. True: a MassMatrixDerivatives, one (n, n) matrix per
        distinct multiset.
    
    Returns
    -------
    dense: (n, n, n, ..., n) array (v trailing joint axes; or (B, ...)) with
    D[i, j, a_1, ..., a_v] = d^v M_ij / dq_a1 ... dq_av, symmetric in (i, j) and in the a's.
    compact: MassMatrixDerivatives with read-only .values (n, n, m) (or (B, n, n, m)),
    m = C(n + v - 1, v), and .index (m, v) int64: values[:, :, c] = d^v M / dq_b1 ... dq_bv for
    the sorted multiset b = index[c], colex order (as FkDerivatives.index); .dense() is the dense
    tensor.
    
    Notes
    -----
    The Leibniz rule over M = sum_r J_r^T M_r J_r (MATH.md §7.5):
    d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r d_{a-g} J_{r,j}, with the
    body-frame derivatives d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...], J_{r,g_u}] (nonzero for
    i < g_1 <= ... <= g_u <= r; MATH.md §4). d_a M_ij = 0 unless min(a) > min(i, j).
    """
def motion_space(chain: typing.Any, q: numpy.typing.ArrayLike, order: int, tol: typing.Any = 1e-09, body: str | int | typing.Sequence[str | int] | None = None) -> MotionSpace | list[MotionSpace]:
    """
    The span of the joint screws and their partial derivatives up to ``order`` at q.
    
    Parameters
    ----------
    chain : Chain
    q : (n,) array
    order : int
        0..screwjet.MAX_ORDER: the spatial joint screws S_i(q) and every
        ``d^v S_i / dq_b1..dq_bv = [S_b1, [S_b2, ... [S_bv, S_i]]]`` (b_v < i, MATH.md §4)
        with v <= order.
    tol : float
        Relative tolerance in (0, 1): singular values above ``tol * s_max`` count.
    body : str, int or list, optional
        Tree only (required there): a link name, a body index or a list of them (a list of
        results). The motion space of a tree target is that of its path chain
        (``tree.chain(body)``: the joints off the path do not move it), q the tree's (n,).
    
    Returns
    -------
    MotionSpace
        ``dim`` and an orthonormal ``basis`` (6, dim) in the spatial frame (the tree's ground
        frame on a Tree).
    
    Raises
    ------
    ValueError
        For a wrong q, order or tol, screws or derivatives that overflow to inf/NaN at q, or a
        workspace over ``screwjet.set_memory_limit``.
    
    Notes
    -----
    The span of all derivatives (order -> infinity) is the span of the joint screws
    S_i(q + dq) over a neighbourhood of q (they are analytic in q), i.e. of every twist the
    chain can have near q. It lies in the Lie closure of the joint screws
    (:func:`lie_closure`), but can be smaller: the partial derivatives of S_i only contain
    brackets with screws of earlier joints on the left (``[S_b1, ... [S_bv, S_i]]``,
    b < i), whereas the closure contains every nested bracket, such as
    ``[S_1, [S_0, S_1]]``: the closure describes all products of the joint exponentials in
    any order and any number of factors, a chain only one ordered product. Two skew
    revolute axes: motion space of dimension 4 (S_0, S_1, [S_0, S_1], [S_0, [S_0, S_1]];
    ad(S_0)^3 = -ad(S_0) for a unit revolute, so higher orders add nothing) against a
    closure of dimension 6 (se3).
    """
def point_derivatives(chain: typing.Any, qs: numpy.typing.ArrayLike, point: numpy.typing.ArrayLike | None = None, body: str | int | typing.Sequence[str | int] | None = None, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Classical position, velocity, acceleration, jerk, ... of a point fixed on the target.
    
    Parameters
    ----------
    chain : Chain
    qs : (k + 2, n) or (B, k + 2, n) array
        Rows q, q', ..., q^(k+1).
    point : (3,) array, optional
        The point in the target's frame (default: its origin).
    body : int, optional
        Target body (default: the tip).
    
    Returns
    -------
    (k + 2, 3) array (or (B, k + 2, 3)): row m is d^m x / dt^m in spatial coordinates, x the
    point's position: row 1 is its velocity, row 2 its (classical) acceleration, row 3 its
    jerk. These are the linear parts of the hybrid twist derivatives at that point,
    x^(m+1) = v^(m) + sum_j C(m, j) w^(m-j) x x^(j) with V^s = (w, v) (MATH.md §6); they
    differ from the linear parts of the spatial and body twist derivatives.
    """
def screw_derivatives(chain: typing.Any, q: numpy.typing.ArrayLike, order: int, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, num_threads: int = 1) -> ScrewDerivatives | list[ScrewDerivatives]:
    """
    Partial derivatives of order `order` of the joint screws at q, compact (MATH.md §4).
    
    spatial: d^v S_i / dq_b1..dq_bv = [S_b1, [S_b2, ... [S_bv, S_i]]] for b_v < i, else 0;
    body:    d^v J_i / dq_b1..dq_bv = [[[J_i, J_b1], J_b2], ... J_bv] for b_1 > i, else 0;
    hybrid:  the Leibniz rule over H_i = S_i + N(p) S_i (every multiset is nonzero).
    Each distinct spatial/body entry costs one Lie bracket of the order below.
    
    Parameters
    ----------
    chain : Chain
    q : (n,) or (B, n) array
    order : int
        1..screwjet.MAX_ORDER.
    frame : {'spatial', 'body', 'hybrid'} or Frame
    body : int, str or list, optional
        Target body r (body and hybrid frames are those of body r; only joints 0..r count).
        Tree (required): a frame (link) name, a body index or a list of them (a list of results):
        values over the target's path joints, index in tree joint numbers (the path's canonical
        order, each index renamed to its tree joint), dof and dense() the tree's.
    num_threads : int
        Worker threads for a batch.
    
    Returns
    -------
    ScrewDerivatives
        .values (6, m) / (B, 6, m), .index (m, order + 1), .dense(). m = C(n + v - 1, v + 1)
        for spatial and body, n C(n + v - 1, v) for hybrid.
    
    Raises
    ------
    ValueError
        Wrong shape, NaN/inf in q, order out of range, unknown frame, or a workspace over the
        memory limit (screwjet.set_memory_limit).
    """
def screw_taylor(chain: typing.Any, q: numpy.typing.ArrayLike, dq: numpy.typing.ArrayLike, order: int, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Order-k Taylor polynomial of the joint screws at q, evaluated at dq: approximates the
    (6, n) jacobian(chain, q + dq, frame). Built from the compact derivatives,
    X_i(q + d) ~ sum_{v <= k} sum_b d_b1 ... d_bv / (mult(b)!) d^v X_i / dq_b (MATH.md §4-5).
    On a Tree, body= (required) is a link name, a body index or a list of them (a leading axis
    per target): approximates jacobian(tree, q + dq, frame, body), (6, n) with zero columns off
    the target's path.
    """
def se3_inverse(T: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Inverse of a rigid 4x4 pose, [[R^T, -R^T p], [0, 1]].
    """
def sea_motor_trajectory(model: typing.Any, qs: numpy.typing.ArrayLike, stiffness: typing.Any, motor_inertia: typing.Any, num_threads: int = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Motor trajectory of series elastic actuators that realises a link trajectory.
    
    Parameters
    ----------
    model : DynamicModel
        The rigid links.
    qs : (k + 5, n) or (B, k + 5, n) array
        Rows q, q', ..., q^(k+4) of the desired link motion (k >= 0; at least 5 rows).
    stiffness : (n,) array
        Joint spring constants K_i > 0.
    motor_inertia : (n,) array
        Motor (rotor) inertias B_i >= 0, reflected to the joint side.
    
    Returns
    -------
    tuple (theta, tau_m): theta (k + 3, n) rows theta, theta', ..., theta^(k+2) of the motor
    positions, tau_m (k + 1, n) rows tau_m, ..., tau_m^(k) of the motor torques (leading B for
    a batch).
    
    Notes
    -----
    The model M q'' + C q' + g = K (theta - q), B theta'' + K (theta - q) = tau_m is flat in
    the link positions: with tau^(l) from inverse_dynamics_time_derivatives,
    theta^(l) = q^(l) + K^-1 tau^(l) and tau_m = B theta'' + tau, which needs tau and tau''
    (hence q to q'''').
    """
def set_memory_limit(bytes: typing.Any) -> None:
    """
    Sets the byte limit checked before allocating workspaces and dense tensors.
    """
def singularity_escape(chain: typing.Any, q: numpy.typing.ArrayLike, task: typing.Any = 'pose', point: numpy.typing.ArrayLike | None = None, tol: typing.Any = 1e-09, body: str | int | typing.Sequence[str | int] | None = None) -> SingularityEscape | list[SingularityEscape]:
    """
    Directions the tip cannot take at first order, and whether second order reaches them.
    
    Parameters
    ----------
    chain : Chain
    q : (n,) array
    task : {'pose', 'position'}
        'pose': the spatial twist of the tip, J the spatial Jacobian (6, n);
        'position': a point fixed on the tip, J its (3, n) Jacobian.
    point : (3,) array, optional
        The point in the tip's frame (position task only; default: the tip origin).
    tol : float
        Relative tolerance in (0, 1): rank of J (singular values above ``tol * s_max``); a
        form is zero, or an eigenvalue of it counts as nonzero, relative to ``tol`` times the
        size of the second-order terms (pose: max_ij |S_i||S_j|; position: the largest of
        |D^2 p| and the columns of J).
    body : str, int or list, optional
        Tree only (required there): the target (its frame is the "tip"), a link name, a body
        index or a list of them (a list of results). The result is that of the target's path
        chain (``tree.chain(body)``), the joints off the path (which never move the target)
        left out of the analysis: ``forms`` (c, n, n) and ``kernel`` (n, k) are in tree joint
        numbers, zero off the path, and ``kernel`` spans ker J over the path's joints.
    
    Returns
    -------
    SingularityEscape
        ``rank``, ``directions`` (a basis of the complement of image J), ``forms``, ``kernel``,
        ``sides`` (the forms on ker J: the boundary test) and ``full_sides`` (over all x).
    
    Raises
    ------
    ValueError
        For an unknown task, a point with the pose task or of the wrong shape, a wrong q,
        NaN/inf, a bad tol, a Jacobian or Hessian that overflows to inf/NaN at q, or forms
        and workspaces over ``screwjet.set_memory_limit``.
    
    Notes
    -----
    For u orthogonal to image J and any joint motion q + t x + (t^2 / 2) y + O(t^3), the
    u-component of the tip's displacement is (t^2 / 2) Q_u(x) + O(t^3) because u^T J y = 0:
    
    - pose: the displacement log(f(q(t)) f(q)^-1) = t J x + (t^2 / 2)(J y + F_2(x)) + O(t^3)
      with F_2(x) = sum_{j<i} [S_j, S_i] x_j x_i (MATH.md §6, §7.4), so
      Q_u(x) = u^T F_2(x), A = sym(u^T [S_j, S_i]) for j < i;
    - position: p(q(t)) = p + t J x + (t^2 / 2)(J y + D^2 p[x, x]) + O(t^3), Q_u(x) =
      u . D^2 p[x, x] with the point's Hessian D^2 p from ``fk_derivatives(chain, q, 2)``
      (d^2 f / dq_a dq_b = hat(S_a) hat(S_b) f, a <= b, MATH.md §5).
    
    The tip reaches a point p + s u (s small) without moving along image J only with x in
    ker J, so ``sides`` classifies Q_u on ker J (MATH.md §7.4). Example: a planar 2R arm
    with links 2 and 1 folded at q = (0, pi) has its tip on the inner workspace circle of
    radius 1: 'one-sided', the direction pointing away from the centre; stretched, the tip
    can move inward only. The form over all x (``full_sides``) is kept for reference: its
    sign pattern mixes in motions along image J and says nothing about the boundary. The
    basis of the complement is rotated by the right singular vectors of the linear map
    u -> K^T A_u K (u -> A_u when ker J = {0}), so directions whose restricted form
    vanishes (which need third order) come last, separate from the others.
    """
def skew(w: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Skew matrix of a 3-vector: skew(w) @ x == cross(w, x). Returns (3, 3).
    """
def twist_derivatives(chain: typing.Any, qs: numpy.typing.ArrayLike, frame: typing.Literal['spatial', 'body', 'hybrid', 'world', 'local', 'local_world_aligned'] | Frame = 'spatial', body: str | int | typing.Sequence[str | int] | None = None, all_bodies: bool = False, num_threads: int = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    Twist, acceleration, jerk, jounce, ... of the target along a joint motion (MATH.md §6).
    
    Parameters
    ----------
    chain : Chain
    qs : (k + 2, n) or (B, k + 2, n) array
        Rows q, q', q'', ..., q^(k+1) at one instant (k = 0..screwjet.MAX_ORDER).
    frame : {'spatial', 'body', 'hybrid'} or Frame
        spatial: V^s with hat(V^s) = dC/dt C^-1; body: V^b with hat(V^b) = C^-1 dC/dt;
        hybrid: (w^s, dp/dt), the target origin's velocity with spatial axes.
    body : int, optional
        Target body (default: the tip).
    all_bodies : bool
        Every body at once: the target is body r = 0..n-1 (its own frame and origin).
    
    Returns
    -------
    (k + 1, 6) array, or (n, k + 1, 6) with all_bodies, with a leading B for a batch:
    row m is d^m V / dt^m, (w, v). Only the hybrid rows' linear part is a classical
    (point) velocity, acceleration, jerk; the spatial and body rows' linear parts are not:
    use point_derivatives for the derivatives of a point.
    
    Notes
    -----
    The O(n k^2) forward recursion
    S_i^(m+1) = sum_l C(m, l) [V_{i-1}^(l), S_i^(m-l)],
    V_i^(l) = V_{i-1}^(l) + sum_m C(l, m) S_i^(m) q_i^(l-m+1);
    body: V^b(m) = Ad(C^-1) D^m V^s with D X = X' - [V^s, X]; hybrid:
    V^h(m) = V^s(m) + sum_j C(m, j) N(p^(j)) V^s(m-j).
    """
def vee(M: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Inverse of hat: the screw (w, v) of a 4x4 se(3) matrix (from its lower triangle).
    """
CPP_VERSION: str
MAX_ORDER: int
__version__: str
