"""genrob.deploy: an adapted policy out of the training stack and onto a robot.

* :mod:`~genrob.deploy.export` (needs torch): base + adapter -> ``policy.onnx`` + ``policy.json``
  (``genrob export``); :mod:`~genrob.deploy.fold` and :mod:`~genrob.deploy.onnx_graph` do the folding.
* :mod:`~genrob.deploy.runtime` (onnxruntime + NumPy, no torch): the control step, with the observation rebuilt
  by :mod:`~genrob.deploy.observation`, genrob's IK and the rules of :mod:`~genrob.deploy.safety`, against the
  :class:`~genrob.deploy.interface.RobotInterface` protocol.
* :mod:`~genrob.deploy.sim`: simulated robots behind that protocol (``genrob deploy --sim``).

Nothing is imported here, so ``import genrob.deploy.runtime`` pulls in no torch. See docs/deploy.md.
"""
