"""On-line stepping (sot-pattern-generator, 2007-2010): steps computed while walking and sent to the pattern
generator. `StepQueue` holds the next footprints, `StepComputerPos` makes them (from where the hands are, seen
by a `StepObserver`), `PGManager` sends them to the `PatternGenerator` (`addStep`), `TimeLine` drives the
three once per step period; `NextStepPgSot` is the older all-in-one; `WhichFootUpper` tells the support foot."""
