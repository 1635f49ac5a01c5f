"""A PsychoPy-style trial loop driven by a ballistic staircase, with a simulated observer standing
in for the participant (replace `respond` with your window's key press).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/trial_loop.py
"""
import ballistic

# Yes/no on the paper's H_accel line, criterion 0.5: d' = 0.25 lies where P("error") = 0.40,
# which Kaernbach's weighted 1-up/1-down (up 0.08 : down 0.12) converges on.
observer = ballistic.Observer("paper:condition=H_accel,c=0.5")
staircase = ballistic.Staircase(rule="1-up-1-down", start=0.4, up_steps=[0.08, 0.04, 0.02],
                                down_steps=[0.12, 0.06, 0.03], min=0.0, max=2.0, trials=120, reversals=None)


def respond(level, trial):
    """The participant: True for "I saw an error"."""
    return observer.respond(level, rng_seed=trial)


trial = 0
while not staircase.finished:
    level = staircase.level          # show a jump with this much added horizontal velocity (m/s)
    saw_error = respond(level, trial)
    staircase.update(saw_error)
    trial += 1

estimate = staircase.estimate()
print(f"{staircase.trials} trials, {staircase.reversals} reversals: "
      f"threshold {estimate['mean']:.3f} m/s (sd {estimate['sd']:.3f}); Table 2: 0.102 m/s")
