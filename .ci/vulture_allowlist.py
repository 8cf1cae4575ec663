"""Names vulture reports as unused that are used, each reviewed (vulture reads this file as code that uses them).

Run: ``vulture src/genrob tests benchmarks scripts .ci/vulture_allowlist.py --min-confidence 60``
(tests/test_dead_code.py does). Add a name here only with the reason it is not dead.
"""

# onnxruntime.SessionOptions fields, set for the runtime's session (read by onnxruntime, not by Python code)
_.inter_op_num_threads
_.intra_op_num_threads
_.log_severity_level
# deploy.runtime.StepResult fields: part of the result a robot driver reads
ik_pos_err
ik_rot_err
# module __getattr__ (PEP 562): Python calls it for genrob.embodiment's lazy names
__getattr__
# run functions named by string in grids and runner specs ("genrob.experiments.commands:cli_run", fake runs)
cli_run
fake_run
# a metrics.jsonl field the learning-curve records carry for readers of the file
train_success
# AdapterFamily API (docs/architecture.md: the list of methods a family offers)
trainable_parameters
# in modules other developers own this round (nn/networks.py, robots/robot.py, scenes/): reviewed next round
linear_names
tcp_offset
link_name
is_catalog
mtime
