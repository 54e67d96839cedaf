"""What the observer infers, and whether a divulged plan is acceptable
(docs/MODEL.md §3, §4).

Modules
-------
streams    the search over stream states that observers and hindsight share (§3)
observers  observer states, estimates and ``check`` (§3)
hindsight  stipulations in hindsight, ``later(φ)`` and ``later(k, φ)`` (§3.1)
verify     every condition on a divulged plan, checked by the §2–§3 algorithms (§4)
"""
