; One spare for two drives, and the courier must arrive with a sound tyre: a
; second flat needs the pump, which may fail again and again, so no strong plan
; exists; retrying the pump is a strong-cyclic one.
(define (problem deliver) (:domain courier)
  (:objects depot left right office - place)
  (:init (at depot) (spare)
         (road depot left) (road left depot) (road depot right) (road right depot)
         (road left office) (road right office))
  (:goal (and (at office) (not (flat)))))
