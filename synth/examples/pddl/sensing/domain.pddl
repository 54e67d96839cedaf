; A robot crosses a home to the yard.  A private room may be occupied by a
; guest; the robot may enter it only after its sensor has found it empty.
; Sensing a room decides, non-deterministically, whether the guest is there.
(define (domain sensing)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions
                 :non-deterministic)
  (:types room)
  (:predicates
    (at ?r - room)
    (link ?a ?b - room)
    (private ?r - room)
    (checked ?r - room)
    (occupied ?r - room))

  (:action sense
    :parameters (?r - room)
    :precondition (and (private ?r) (not (checked ?r)))
    :effect (and (checked ?r) (oneof (occupied ?r) (and))))

  (:action move
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (link ?a ?b)
                       (or (not (private ?b))
                           (and (checked ?b) (not (occupied ?b)))))
    :effect (and (not (at ?a)) (at ?b))))
