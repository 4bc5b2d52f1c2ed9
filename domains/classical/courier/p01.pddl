; The direct road depot-c costs 10; the detour depot-a-b-c costs 2+2+2.
; Optimal: load k1 at depot (1), drive to a (2), b (2), c (2), unload (1) = 8.
(define (problem detour)
  (:domain courier)
  (:objects depot a b c - place  k1 - package)
  (:init (van-at depot) (at k1 depot)
         (road depot a) (road a b) (road b c) (road depot c)
         (road a depot) (road b a) (road c b) (road c depot)
         (= (length depot a) 2) (= (length a b) 2) (= (length b c) 2) (= (length depot c) 10)
         (= (length a depot) 2) (= (length b a) 2) (= (length c b) 2) (= (length c depot) 10)
         (= (total-cost) 0))
  (:goal (at k1 c))
  (:metric minimize (total-cost)))
