; Bring the robot from the hall to the bedroom.  The bedroom door may be
; locked; the long way round goes through the kitchen and the garden.
(define (problem deliver)
  (:domain home)
  (:objects hall kitchen garden bedroom - room
            front - door)
  (:init (at hall)
         (door front hall bedroom) (door front bedroom hall)
         (passage hall kitchen) (passage kitchen hall)
         (passage kitchen garden) (passage garden kitchen)
         (passage garden bedroom) (passage bedroom garden))
  (:goal (at bedroom)))
