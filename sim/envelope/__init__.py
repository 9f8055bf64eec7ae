"""Wind envelope of each airframe (issue 20): the steady wind it holds in hover per
direction and in cruise, and the 1-cosine gusts it rejects from hover, from trims of the
plant model with its actuator limits (:mod:`sim.envelope.compute`); campaign crash verdicts
against it (:mod:`sim.envelope.verdict`). Pure numerics: no clock, no I/O."""
