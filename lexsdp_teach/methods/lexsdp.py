r"""The lexicographic SDP: each level of Algorithm 1 as the SDP (67), thesis (76)-(86).

The level problem is the same as the lexicographic QP's (:mod:`.lexqp`); it is handed to the
solver in the form of (67): minimise :math:`\gamma` subject to the epigraph LMI (83)-(84) and
the diagonal LMIs (85)-(86), built by :func:`lexsdp_teach.lmi.build_level_sdp`. The cascade
(locking equalities and violated rows, keeping satisfied rows) is shared,
:mod:`.cascade`.
"""

from __future__ import annotations

from ..lmi import build_level_sdp

__all__ = ["build_level_sdp"]
