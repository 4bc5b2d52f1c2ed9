; The Sussman anomaly: c on a; goal a on b on c.
(define (problem sussman)
  (:domain stacks)
  (:objects a b c - block)
  (:init (on c a) (ontable a) (ontable b) (clear c) (clear b) (handempty))
  (:goal (and (on a b) (on b c))))
