# Headless: DNS returns every ready replica, and the client balances over them itself with gRPC's
# round_robin policy:  pcm simplify IN OUT --server dns:///pcm.NAMESPACE.svc.cluster.local:50051
apiVersion: v1
kind: Service
metadata:
  name: pcm
  labels:
    app.kubernetes.io/name: pcm
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: pcm
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
