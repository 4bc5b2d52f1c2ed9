; The valve s-a is worn, but a is wet through s-b-a: close b-a before servicing s-a.
(define (problem fields)
  (:domain irrigation)
  (:objects s a b c d - node)
  (:init (spring s)
         (pipe s a) (pipe s b) (pipe b a) (pipe a c) (pipe b d)
         (open s b) (open b a) (worn s a))
  (:goal (and (wet c) (wet d) (serviced s a))))
