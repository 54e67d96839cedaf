; With a second spare every flat on the way can be changed: a strong plan exists.
(define (problem deliver-two-spares) (:domain courier)
  (:objects depot left right office - place)
  (:init (at depot) (spare) (second-spare)
         (road depot left) (road left depot) (road depot right) (road right depot)
         (road left office) (road right office))
  (:goal (and (at office) (not (flat)))))
