; The same home without the garden passage to the bedroom: if the bedroom
; door is locked the robot cannot get in, so no plan reaches the goal.
(define (problem deliver-no-garden)
  (:domain home)
  (:objects hall kitchen garden bedroom - room
            front - door)
  (:init (at hall)
         (door front hall bedroom) (door front bedroom hall)
         (passage hall kitchen) (passage kitchen hall)
         (passage kitchen garden) (passage garden kitchen))
  (:goal (at bedroom)))
