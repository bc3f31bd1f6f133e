import sys
T = sys.argv[1]  # chosen temperature string, e.g. 0.2
p = 'bench/bench_picker.py'
s = open(p).read()
s = s.replace("""          'dagger_prev': 'dagger_prev_1m', 'dagger_prev_sampled': 'dagger_prev_1m'}""",
"""          'dagger_prev': 'dagger_prev_1m', 'dagger_prev_sampled': 'dagger_prev_1m',
          'dagger_prev_2m': 'dagger_prev_2m', 'dagger_prev_2m_sampled': 'dagger_prev_2m'}""")
s = s.replace("""``training/EXPERIMENTS.md``), run bare, and ``dagger_prev_sampled`` the same networks sampled
at their own temperature. The v2""", """``training/EXPERIMENTS.md``), run bare, and ``dagger_prev_sampled`` the same networks sampled
at their own temperature; ``dagger_prev_2m`` / ``dagger_prev_2m_sampled`` the same
configuration trained for 2M steps (session 6b), the shipped one. The v2""")
s = s.replace("""                'dagger_prev': 'ppo', 'dagger_prev_sampled': 'ppo_sampled'}""",
"""                'dagger_prev': 'ppo', 'dagger_prev_sampled': 'ppo_sampled',
                'dagger_prev_2m': 'ppo', 'dagger_prev_2m_sampled': 'ppo_sampled'}""")
s = s.replace("""GROUP_TEMPERATURE = {'ppo_sampled': SAMPLING_TEMPERATURE, 'dagger_sampled': 0.35,
                     'dagger_prev_sampled': DAGGER_SAMPLING_TEMPERATURE}""",
"""GROUP_TEMPERATURE = {'ppo_sampled': SAMPLING_TEMPERATURE, 'dagger_sampled': 0.35,
                     'dagger_prev_sampled': 0.2,
                     'dagger_prev_2m_sampled': DAGGER_SAMPLING_TEMPERATURE}""")
s = s.replace("""0.35 for the session-5 DAgger networks (``dagger_500k``, no longer shipped); the shipped
DAgger network (``dagger_prev_1m`` seed 0 = ``models/dagger_picker.onnx``) samples at
:data:`darkstore_picker.policy.DAGGER_SAMPLING_TEMPERATURE`, as ``policy:=dagger_sampled``.""",
"""0.35 for the session-5 DAgger networks (``dagger_500k``), 0.2 for the session-6 1M ones
(``dagger_prev_1m``; neither shipped any more); the shipped DAgger network (``dagger_prev_2m``
seed 0 = ``models/dagger_picker.onnx``, session 6b) samples at
:data:`darkstore_picker.policy.DAGGER_SAMPLING_TEMPERATURE`, as ``policy:=dagger_sampled``.""")
s = s.replace("""  logits (``policy_kwargs.prev_move_logits: gated``, 1M environment steps, session 6), three
  seeds, bare / sampled at its own validated temperature;""",
"""  logits (``policy_kwargs.prev_move_logits: gated``, 1M environment steps, session 6), three
  seeds, bare / sampled at its own validated temperature; ``dagger_prev_2m`` /
  ``dagger_prev_2m_sampled``: the same at 2M steps (session 6b; seed 0 is shipped);""")
open(p, 'w').write(s)
p = 'bench/summarize.py'
s = open(p).read()
s = s.replace("""                                       'T = {T} (bare network; 1M steps)'),""",
"""                                       'T = {T} (bare network; 1M steps)'),
               ('dagger_prev_2m', 'DAgger, previous move in the move logits (bare network; '
                                  '2M steps; shipped)'),
               ('dagger_prev_2m_sampled', 'DAgger, previous move in the move logits, sampled '
                                          'at T = {T} (bare network; 2M steps; shipped)'),""")
open(p, 'w').write(s)
p = 'ros2_ws/src/darkstore_picker/darkstore_picker/policy.py'
s = open(p).read()
old = s[s.index('DAGGER_SAMPLING_TEMPERATURE = '):s.index('SAMPLING_TEMPERATURES = ')]
new = f'''DAGGER_SAMPLING_TEMPERATURE = {T}
"""Temperature of ``'dagger_sampled'``: chosen for the shipped DAgger network's configuration
(``prev_move_logits: gated``, 2M steps, session 6b) on validation only, over its three seeds
(``python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.1 0.2 0.35 0.5
0.7 1.0 --min-success 0.999``; training/EXPERIMENTS.md "Session 6"); never on test. (The
DAgger networks no longer shipped have their own: 0.35 for session 5's, 0.2 for session 6's
1M ones.)"""

'''
s = s.replace(old, new)
open(p, 'w').write(s)
