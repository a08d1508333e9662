"""
screwjet._core: the compiled extension (see the screwjet package docstring).

Conventions: screws (w, v), angular first; frames 'spatial' | 'body' | 'hybrid'.
"""
from __future__ import annotations
import enum
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ArgumentTypeError', 'CPP_VERSION', 'Chain', 'DynamicModel', 'FkDerivatives', 'Frame', 'Inertia', 'MAX_ORDER', 'ScrewDerivatives', 'Tree', 'ad_matrix', 'adjoint_matrix', 'body_poses', 'coriolis_matrix', 'derivative_index', 'entry_count', 'exp_screw', 'fk', 'fk_derivatives', 'fk_taylor', 'forward_dynamics', 'get_memory_limit', 'gravity_torques', 'hat', 'inverse_dynamics', 'inverse_dynamics_derivatives', 'inverse_dynamics_time_derivatives', 'inverse_kinematics_derivatives', 'jacobian', 'jacobian_derivative', 'jacobian_time_derivatives', 'lie_bracket', 'mass_matrix', 'mass_matrix_derivatives', 'point_derivatives', 'screw_derivatives', 'screw_taylor', 'se3_inverse', 'sea_motor_trajectory', 'set_memory_limit', 'skew', 'twist_derivatives', 'vee']
class ArgumentTypeError(TypeError, ValueError):
    """
    An argument of the wrong type. A TypeError, and a ValueError too for callers that catch the ValueError earlier versions raised.
    """
class Frame(enum.Enum):
    """
    Frame a screw is written in: SPATIAL (Pinocchio WORLD), BODY (LOCAL), HYBRID (LOCAL_WORLD_ALIGNED: body origin, spatial axes).
    """
    BODY: typing.ClassVar[Frame]
    HYBRID: typing.ClassVar[Frame]
    SPATIAL: typing.ClassVar[Frame]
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
    def from_body(screws: typing.Any, offsets: typing.Any, tip: typing.Any = None, kinds: typing.Any = None) -> Chain:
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
    def from_spatial(screws: typing.Any, home: typing.Any, body_poses: typing.Any = None, kinds: typing.Any = None) -> Chain:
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
    def from_urdf(path_or_xml: typing.Any, base: typing.Any, tip: typing.Any, locked: typing.Any = None, *, max_bytes: typing.Any = 67108864) -> Chain:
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
    def from_body(parents: typing.Any, screws: typing.Any, offsets: typing.Any, kinds: typing.Any = None, joint_names: typing.Any = None, frames: typing.Any = None) -> Tree:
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
    def from_spatial(parents: typing.Any, screws: typing.Any, body_poses: typing.Any = None, kinds: typing.Any = None, joint_names: typing.Any = None, frames: typing.Any = None) -> Tree:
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
    def dense(self, max_bytes: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        The dense tensor D (6, n, n, ..., n) (or (B, 6, n, ...)), order trailing n-axes:
        D[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av, symmetric in the a's, zero outside the
        pattern. Its size is checked first: above max_bytes (default screwjet.get_memory_limit(),
        1 GiB) it raises ValueError and points to the compact form. Returns a new array.
        """
    @property
    def body(self) -> typing.Any:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def frame(self) -> str:
        ...
    @property
    def index(self) -> typing.Any:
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
        (last row zero). MATH.md §5: hat(S_b1) hat(S_b2) ... hat(S_bv) f for sorted b.
    index : (m, v) int64 array
        Sorted multisets of joints (0-based), colex order; m = C(n + v - 1, v).
    dense() : the (4, 4, n, ..., n) tensor.
    """
    def __getstate__(self) -> tuple:
        ...
    def __len__(self) -> int:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type], typing.Any]:
        """
        Pickling support: rebuilt through __new__ and __setstate__ (every protocol).
        """
    def __setstate__(self, arg0: typing.Any) -> None:
        ...
    def dense(self, max_bytes: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        The dense (4, 4, n, ..., n) tensor (or (B, 4, 4, ...)), symmetric in the joint axes.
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
        m > 0 (kg).
    com : (3,) array
        Centre of mass c in the body frame (m).
    inertia : (3, 3) array
        Rotational inertia I_c about the centre of mass, body axes (kg m^2): symmetric positive
        definite with principal moments satisfying the triangle inequality I_1 + I_2 >= I_3
        (the URDF <inertial> block, with its origin's rotation applied).
    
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
    def __init__(self, mass: typing.Any, com: typing.Any, inertia: typing.Any) -> None:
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
    A chain with the inertia of each body and gravity.
    
    Parameters
    ----------
    chain : Chain
    inertias : sequence of n Inertia
        inertias[r] is body r's, in body r's frame (the frame of body_poses(chain, q)[r]).
    gravity : (3,) array
        Gravity in the base (spatial) frame, default (0, 0, -9.81) as in URDF and Pinocchio.
    
    Immutable; may be shared by threads. Workspaces are pooled per model.
    """
    def __getstate__(self) -> tuple[int, tuple, tuple, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        ...
    def __init__(self, chain: typing.Any, inertias: typing.Any, gravity: typing.Any = (0.0, 0.0, -9.81)) -> None:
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
        A copy of the chain.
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
def _check_loop(screws: typing.Any, home: typing.Any, tol: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Private: validates a loop as the C++ Loop::fromSpatial does (raises ValueError) and
    returns its screws as a new (6, n) float array.
    """
def _lie_closure(screws: typing.Any, tol: typing.Any) -> dict:
    """
    Private: the C++ lieClosure (MATH.md §7.3); use screwjet.lie_closure.
    
    Returns
    -------
    dict with dim, basis (6, dim), kind, direction, point, pitch, normal, centre (None where they
    do not apply) and rotation_rank.
    """
def _local_mobility(screws: typing.Any, q: typing.Any, order: typing.Any, tol: typing.Any, closure_tol: typing.Any) -> dict:
    """
    Private: the C++ localMobility (MATH.md §7.2); use screwjet.local_mobility.
    
    Returns
    -------
    dict with first_order_dof, dof, kind, branches (list of (n, d) arrays), rulings (n, r), kernel, cokernel,
    conditions (tuples (order, directions, residual, satisfied, forms or None)), order, tol and
    notes.
    """
def _motion_space(chain: typing.Any, q: typing.Any, order: typing.Any, tol: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Private: the C++ motionSpace (MATH.md §7.3); use screwjet.motion_space.
    
    Returns
    -------
    (6, dim) array (new): an orthonormal basis of the span of S_i(q) and their derivatives.
    """
def _quadric_cone(forms: typing.Any, tol: typing.Any) -> tuple[list, int, str]:
    """
    Private: the common zero set of quadratic forms a^T A_l a on R^m as a union of
    subspaces (the order-2 step of local_mobility); returns (spaces, cone_dim, note).
    """
def _singularity_escape(chain: typing.Any, q: typing.Any, task: typing.Any, point: typing.Any, tol: typing.Any) -> dict:
    """
    Private: the C++ singularityEscape (MATH.md §7.4); use screwjet.singularity_escape.
    
    Returns
    -------
    dict with rank, directions (rows, c), forms (c, n, n), sides (the forms on ker J),
    kernel (n, n - rank), full_sides (the forms over all x) and notes.
    """
def ad_matrix(X: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    ad(X) = [[skew(w), 0], [skew(v), skew(w)]], 6x6, with [X, Y] = ad(X) Y.
    """
def adjoint_matrix(T: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Ad(C) = [[R, 0], [skew(p) R, R]] of a rigid 4x4 pose: hat(Ad(C) X) = C hat(X) C^-1.
    """
def body_poses(chain: typing.Any, q: typing.Any, num_threads: typing.Any = 1) -> typing.Any:
    """
    Poses C_r(q) of every body.
    
    Returns
    -------
    (n, 4, 4) or (B, n, 4, 4) array (new); [r] is the body moved by joint r (a Tree: every body).
    """
def coriolis_matrix(model: typing.Any, q: typing.Any, qd: typing.Any, form: typing.Any = 'lie', num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def derivative_index(n: typing.Any, order: typing.Any, frame: typing.Any = 'spatial') -> numpy.typing.NDArray[numpy.int64]:
    """
    The (m, order + 1) rows (i, b_1, ..., b_v) of the canonical entry order (see ScrewDerivatives).
    """
def entry_count(n: typing.Any, order: typing.Any, frame: typing.Any = 'spatial') -> int:
    """
    Number of distinct nonzero order-`order` entries for n joints: C(n + v - 1, v + 1)
    (spatial, body) or n C(n + v - 1, v) (hybrid); n for order 0.
    """
def exp_screw(X: typing.Any, t: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    exp(hat(X) t) in closed form for a joint screw X: unit w (revolute, helical: Rodrigues)
    or w = 0 and unit v (prismatic: translation v t). Returns (4, 4).
    """
def fk(chain: typing.Any, q: typing.Any, num_threads: typing.Any = 1, body: typing.Any = None) -> typing.Any:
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
def fk_derivatives(chain: typing.Any, q: typing.Any, order: typing.Any, body: typing.Any = None, num_threads: typing.Any = 1) -> FkDerivatives:
    """
    Partial derivatives of order `order` of the target pose f(q) (MATH.md §5).
    
    d^v f / dq_b1 ... dq_bv = hat(S_b1) hat(S_b2) ... hat(S_bv) f for b sorted ascending,
    one 3 x 4 cross-product block per distinct multiset. Returns FkDerivatives.
    """
def fk_taylor(chain: typing.Any, q: typing.Any, dq: typing.Any, order: typing.Any, body: typing.Any = None, terms: typing.Any = False) -> numpy.typing.NDArray[numpy.float64]:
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
    body : int, optional
    terms : bool
        Return the homogeneous parts by degree, (k + 1, 4, 4), instead of their sum.
    
    Returns
    -------
    (4, 4) (or (B, 4, 4), or (k + 1, 4, 4) with terms=True).
    """
def forward_dynamics(model: typing.Any, q: typing.Any, qd: typing.Any, tau: typing.Any, num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def get_memory_limit() -> int:
    """
    Bytes allowed for any workspace or dense tensor that grows like n^order (default 1 GiB).
    """
def gravity_torques(model: typing.Any, q: typing.Any, num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def hat(X: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    hat(X) = [[skew(w), v], [0, 0]] for a screw X = (w, v) of shape (6,). Returns (4, 4).
    """
def inverse_dynamics(model: typing.Any, q: typing.Any, qd: typing.Any, qdd: typing.Any, num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def inverse_dynamics_derivatives(model: typing.Any, q: typing.Any, qd: typing.Any, qdd: typing.Any, num_threads: typing.Any = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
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
def inverse_dynamics_time_derivatives(model: typing.Any, qs: typing.Any, num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def inverse_kinematics_derivatives(chain: typing.Any, q: typing.Any, twists: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, null_space: typing.Any = None, mode: typing.Any = 'exact', rcond: typing.Any = 1e-10) -> numpy.typing.NDArray[numpy.float64]:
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
    body : int, optional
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
def jacobian(chain: typing.Any, q: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, num_threads: typing.Any = 1) -> typing.Any:
    """
    The joint screws at q: the columns of the Jacobian of the target frame (MATH.md §3).
    
    Parameters
    ----------
    chain : Chain
    q : (n,) or (B, n) array
    frame : {'spatial', 'body', 'hybrid'} or Frame
        spatial: S_i = Ad(C_i) X_i (Pinocchio WORLD); body: Ad(F^-1) S_i in the target frame F
        (LOCAL); hybrid: (w_i, v_i + w_i x p), the target origin p with spatial axes
        (LOCAL_WORLD_ALIGNED). Pinocchio's names are accepted too.
    body : int, str or list, optional
        Target body r (0-based): only joints 0..r move it, columns i > r are zero. Default: the tip.
        Tree (required): a frame (link) name, a body index or a list of them; columns off the
        target's path are zero, and a list gives a leading axis per target.
    num_threads : int
    
    Returns
    -------
    (6, n) or (B, 6, n) array (new), rows (w, v): the twist of the target is J @ q'.
    """
def jacobian_derivative(chain: typing.Any, q: typing.Any, order: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, max_bytes: typing.Any = None, num_threads: typing.Any = 1, out: typing.Any = None) -> typing.Any:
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
def jacobian_time_derivatives(chain: typing.Any, qs: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, num_threads: typing.Any = 1) -> typing.Any:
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
def mass_matrix(model: typing.Any, q: typing.Any, num_threads: typing.Any = 1) -> numpy.typing.NDArray[numpy.float64]:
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
def mass_matrix_derivatives(model: typing.Any, q: typing.Any, order: typing.Any = 1, compact: typing.Any = False, num_threads: typing.Any = 1) -> typing.Any:
    """
    Partial derivatives of order v of the mass matrix, from the screw derivatives.
    
    Parameters
    ----------
    model : DynamicModel
    q : (n,) or (B, n) array
    order : int
        v in 1..screwjet.MAX_ORDER.
    compact : bool
        False (default): the dense tensor. True: one (n, n) matrix per distinct multiset.
    
    Returns
    -------
    dense: (n, n, n, ..., n) array (v trailing joint axes; or (B, ...)) with
    D[i, j, a_1, ..., a_v] = d^v M_ij / dq_a1 ... dq_av, symmetric in (i, j) and in the a's.
    compact: a tuple (values, index): values (n, n, m) (or (B, n, n, m)), m = C(n + v - 1, v),
    values[:, :, c] = d^v M / dq_b for the sorted multiset b = index[c]; index (m, v) int64,
    the multisets in colex order (the order of fk_derivatives' index).
    
    Notes
    -----
    The Leibniz rule over M = sum_r J_r^T M_r J_r (MATH.md §7.5):
    d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r d_{a-g} J_{r,j}, with the
    body-frame derivatives d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...], J_{r,g_u}] (nonzero for
    i < g_1 <= ... <= g_u <= r; MATH.md §4). d_a M_ij = 0 unless min(a) > min(i, j).
    """
def point_derivatives(chain: typing.Any, qs: typing.Any, point: typing.Any = None, body: typing.Any = None, num_threads: typing.Any = 1) -> typing.Any:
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
def screw_derivatives(chain: typing.Any, q: typing.Any, order: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, num_threads: typing.Any = 1) -> typing.Any:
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
def screw_taylor(chain: typing.Any, q: typing.Any, dq: typing.Any, order: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Order-k Taylor polynomial of the joint screws at q, evaluated at dq: approximates the
    (6, n) jacobian(chain, q + dq, frame). Built from the compact derivatives,
    X_i(q + d) ~ sum_{v <= k} sum_b d_b1 ... d_bv / (mult(b)!) d^v X_i / dq_b (MATH.md §4-5).
    """
def se3_inverse(T: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Inverse of a rigid 4x4 pose, [[R^T, -R^T p], [0, 1]].
    """
def sea_motor_trajectory(model: typing.Any, qs: typing.Any, stiffness: typing.Any, motor_inertia: typing.Any, num_threads: typing.Any = 1) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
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
    Sets the byte limit checked before allocating derivative workspaces and dense tensors.
    """
def skew(w: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Skew matrix of a 3-vector: skew(w) @ x == cross(w, x). Returns (3, 3).
    """
def twist_derivatives(chain: typing.Any, qs: typing.Any, frame: typing.Any = 'spatial', body: typing.Any = None, all_bodies: typing.Any = False, num_threads: typing.Any = 1) -> typing.Any:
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
    Inverse of hat: the screw (w, v) of a 4x4 se(3) matrix (read from its lower triangle).
    """
CPP_VERSION: str
MAX_ORDER: int
__version__: str
