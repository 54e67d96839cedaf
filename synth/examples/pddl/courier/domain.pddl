; A courier drives from the depot to the office, by the left or the right road.
; Any drive may end with a flat tyre.  A spare in the trunk fixes a flat (a
; second spare, if there is one, the next); without one the courier pumps the
; tyre, which may not hold (try again).
(define (domain courier)
  (:requirements :typing :negative-preconditions :non-deterministic)
  (:types place)
  (:predicates (at ?p - place) (road ?a - place ?b - place) (flat) (spare) (second-spare))
  (:action drive
    :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (road ?a ?b) (not (flat)))
    :effect (and (not (at ?a)) (at ?b) (oneof (and) (flat))))
  (:action change
    :parameters ()
    :precondition (and (flat) (spare))
    :effect (and (not (flat)) (not (spare))))
  (:action change-again
    :parameters ()
    :precondition (and (flat) (not (spare)) (second-spare))
    :effect (and (not (flat)) (not (second-spare))))
  (:action pump
    :parameters ()
    :precondition (flat)
    :effect (oneof (not (flat)) (and))))
